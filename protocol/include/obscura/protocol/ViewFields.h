#pragma once
// Bounds of the slice-view and measurement fields (PROTOCOL.md "Slice
// views"), shared by the decoders, the server and the tests.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace obscura::protocol {

inline constexpr std::size_t MAX_VIEW_NAME_CHARS = 32;
inline constexpr std::uint32_t MAX_VIEW_ID = 0xFFFF;  // the frame header's u16
inline constexpr double MAX_FOV_MM = 1e5;
inline constexpr double MAX_SLAB_MM = 1000.0;
inline constexpr double MAX_WINDOW = 1e9;  // data units
inline constexpr double MAX_REGION_MM = 1e4;
inline constexpr std::size_t MAX_MEASURE_ID_CHARS = 64;
inline constexpr std::size_t MAX_HELLO_CAPABILITIES = 16;
inline constexpr std::size_t MAX_CAPABILITY_CHARS = 32;
// reference_lines of one view_state: one per other view.
inline constexpr std::size_t MAX_REFERENCE_LINES = 64;

// 1..32 of [a-z0-9_-]: a view name is echoed and logged, so no other bytes.
inline bool isViewName(std::string_view s) {
    if (s.empty() || s.size() > MAX_VIEW_NAME_CHARS) return false;
    for (const char c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
            return false;
    return true;
}

}  // namespace obscura::protocol
