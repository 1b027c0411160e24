#pragma once
// A 5x7 bitmap font built into the binary for burned-in screenshot
// annotations: a server needs no font file (nor a font library) at run
// time, and the same text gives the same pixels on every machine, so
// annotated images are reproducible. Upper case, digits, a little
// punctuation and a lower-case 'm' (for "mm"); other lower-case letters
// are drawn as capitals, anything else as '?'.
#include <array>
#include <cstdint>

namespace obscura::bitmap_font {

inline constexpr int GLYPH_WIDTH = 5;
inline constexpr int GLYPH_HEIGHT = 7;
inline constexpr int ADVANCE = 6;  // glyph and one column of space

// Rows top first; bit 4 is the leftmost column.
using Glyph = std::array<std::uint8_t, GLYPH_HEIGHT>;

const Glyph& glyph(char c);

}  // namespace obscura::bitmap_font
