#pragma once
// One slice-view frame: the CPU slice renderer's image, encoded and framed
// with its view_id (PROTOCOL.md 4.3). Runs on a worker thread, never on the
// GL render thread.
#include <cstdint>

#include "obscura/protocol/Types.h"
#include "obscura/session/FrameSink.h"
#include "obscura/session/SliceViewSet.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// Lossless encodings (png, raw) carry the pixel checksum; jpeg does not.
Result<FrameBytes> renderSliceFrame(const Volume& volume, const SliceJob& job,
                                    protocol::Encoding encoding, int jpegQuality,
                                    const SliceLimits& limits);

}  // namespace obscura
