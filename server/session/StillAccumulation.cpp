#include "obscura/session/StillAccumulation.h"

#include <algorithm>

namespace obscura {

namespace {

std::size_t channelCount(int width, int height) {
    if (width <= 0 || height <= 0) return 0;
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4;
}

}  // namespace

int StillAccumulation::add(std::vector<std::uint8_t>& rgba, int width, int height, int pass) {
    const std::size_t channels = channelCount(width, height);
    if (channels == 0 || rgba.size() != channels) {  // not a frame: nothing to average
        release();
        return 1;
    }
    const bool continues =
        pass > 0 && pass == mPasses && mPasses < MAX_PASSES && width == mWidth && height == mHeight;
    if (!continues) {
        restart(rgba, width, height);
        return mPasses;
    }
    ++mPasses;
    const auto n = static_cast<unsigned>(mPasses);
    for (std::size_t i = 0; i < channels; ++i) {
        mSum[i] = static_cast<std::uint16_t>(mSum[i] + rgba[i]);
        rgba[i] = static_cast<std::uint8_t>((mSum[i] + n / 2) / n);  // rounded mean
    }
    return mPasses;
}

void StillAccumulation::restart(std::span<const std::uint8_t> rgba, int width, int height) {
    mSum.assign(rgba.begin(), rgba.end());
    mWidth = width;
    mHeight = height;
    mPasses = 1;
}

void StillAccumulation::release() {
    // Not `mSum = {}`: assigning an empty list keeps the capacity.
    std::vector<std::uint16_t>().swap(mSum);
    mWidth = 0;
    mHeight = 0;
    mPasses = 0;
}

}  // namespace obscura
