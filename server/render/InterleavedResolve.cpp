#include "obscura/render/InterleavedResolve.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace obscura {

namespace {

// Index i of [0, n) mirrored about the edge pixels (-1 -> 1, n -> n - 2).
int mirrored(int i, int n) {
    if (i < 0) return std::min(1, n - 1);
    if (i >= n) return std::max(n - 2, 0);
    return i;
}

// out = the [1 2 1] tent of one row of vertical sums, / 16 rounded. The
// inside runs over channel values 4 apart, which the compiler vectorises;
// the two edge pixels mirror.
void horizontalTent(const std::vector<std::uint16_t>& column, int width, std::uint8_t* out) {
    const auto tent = [&](std::size_t left, std::size_t at, std::size_t right) {
        return static_cast<std::uint8_t>((column[left] + 2 * column[at] + column[right] + 8) >> 4);
    };
    const std::size_t values = static_cast<std::size_t>(width) * 4;
    if (width == 1) {
        for (std::size_t k = 0; k < 4; ++k) out[k] = tent(k, k, k);
        return;
    }
    for (std::size_t k = 0; k < 4; ++k) {
        out[k] = tent(4 + k, k, 4 + k);
        out[values - 4 + k] = tent(values - 8 + k, values - 4 + k, values - 8 + k);
    }
    const std::uint16_t* c = column.data();
    for (std::size_t i = 4; i + 4 < values; ++i)
        out[i] = static_cast<std::uint8_t>((c[i - 4] + 2 * c[i] + c[i + 4] + 8) >> 4);
}

}  // namespace

void resolveInterleavedJitter(std::span<std::uint8_t> rgba, int width, int height) {
    if (width <= 0 || height <= 0) return;
    const std::size_t rowValues = static_cast<std::size_t>(width) * 4;
    if (rgba.size() < rowValues * static_cast<std::size_t>(height)) return;
    // The source rows the next output rows still read, and one row of
    // vertical sums (at most 4 * 255, so 16 bits are enough).
    thread_local std::vector<std::uint8_t> above, current;
    thread_local std::vector<std::uint16_t> column;
    above.resize(rowValues);
    current.resize(rowValues);
    column.resize(rowValues);
    const auto row = [&](int y) { return rgba.data() + static_cast<std::size_t>(y) * rowValues; };

    // `above` holds source row y - 1 (mirrored), which row y - 1's output
    // has overwritten in place; row y + 1 is still the source's own.
    std::copy_n(row(mirrored(-1, height)), rowValues, above.data());
    for (int y = 0; y < height; ++y) {
        std::copy_n(row(y), rowValues, current.data());
        const std::uint8_t* below = y + 1 < height ? row(y + 1)
                                    : height > 1   ? above.data()  // n mirrors to n - 2
                                                   : current.data();
        for (std::size_t i = 0; i < rowValues; ++i)
            column[i] = static_cast<std::uint16_t>(above[i] + 2 * current[i] + below[i]);
        horizontalTent(column, width, row(y));
        std::swap(above, current);
    }
}

}  // namespace obscura
