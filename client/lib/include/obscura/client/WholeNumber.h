#pragma once
// A script's number for a u32 message member (jpeg_quality, still_passes, a
// viewport side): clamped to the type first, since a double outside its
// range does not convert (undefined behaviour). Out-of-range values stay
// out of range for the server to refuse with its error.
#include <algorithm>
#include <cstdint>

namespace obscura::client {

inline std::uint32_t wholeNumberU32(double value) {
    if (!(value > 0.0)) return 0;  // negatives and NaN
    return static_cast<std::uint32_t>(std::min(value, 4294967295.0));
}

}  // namespace obscura::client
