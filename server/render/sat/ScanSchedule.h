#pragma once
// How the x pass of a summed-area table is scheduled (shaders/sat_scan_rows.comp).
#include "obscura/gpu/SoftwareRasteriser.h"

namespace obscura {

enum class ScanSchedule {
    Auto,        // Sequential on CPU rasterisers, Workgroup elsewhere
    Workgroup,   // one workgroup per line: segment scans + a shared-memory scan
    Sequential,  // one thread per line
};

// A GPU wants the workgroup scan (each line's reads stay within one
// workgroup and its cache); llvmpipe runs a workgroup's barriers as
// coroutine switches, which made the x pass 3x slower than one thread per
// line (256^3: ~300 ms against ~100 ms).
inline ScanSchedule resolveSchedule(ScanSchedule schedule) {
    if (schedule != ScanSchedule::Auto) return schedule;
    return currentContextIsSoftwareRasteriser() ? ScanSchedule::Sequential
                                                : ScanSchedule::Workgroup;
}

}  // namespace obscura
