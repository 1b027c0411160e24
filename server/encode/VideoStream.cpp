#include "obscura/encode/VideoStream.h"

namespace obscura {

Result<VideoPacket> VideoStream::encode(std::span<const std::uint8_t> rgba, int width, int height,
                                        double bitrateFactor) {
    std::lock_guard lock(mMutex);
    if (!mEncoder || mEncoder->width() != width || mEncoder->height() != height) {
        mEncoder.reset();
        auto opened = VideoEncoder::open(width, height, mSettings);
        if (!opened) return opened.error();
        mEncoder = std::move(*opened);
    }
    // Cleared before the encode: a request arriving during it asks for the
    // frame after this one, which is the first the requester can use.
    const bool keyframe = mKeyframeWanted.exchange(false);
    mEncoder->setBitrateFactor(bitrateFactor);
    mBitrateKbps = static_cast<std::uint32_t>(mEncoder->bitrateCap() / 1000);
    auto packet = mEncoder->encode(rgba, keyframe);
    if (!packet) {
        mEncoder.reset();
        mKeyframeWanted = true;
    }
    return packet;
}

std::string VideoStream::codecName() const {
    std::lock_guard lock(mMutex);
    return mEncoder ? mEncoder->codecName() : std::string();
}

std::uint32_t VideoStream::bitrateKbps() const {
    return mBitrateKbps;
}

}  // namespace obscura
