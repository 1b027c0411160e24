#include "StreamDecoder.h"

#include <algorithm>

namespace obscura::native {

namespace p = protocol;
using Clock = std::chrono::steady_clock;

std::vector<p::Encoding> decodableEncodings() {
    std::vector<p::Encoding> encodings;
    if (client::VideoDecoder::available()) encodings.push_back(p::Encoding::H264);
    encodings.insert(encodings.end(), {p::Encoding::Jpeg, p::Encoding::Png, p::Encoding::Raw});
    return encodings;
}

p::Encoding usableEncoding(p::Encoding wanted, const std::vector<p::Encoding>& offered) {
    const auto ours = decodableEncodings();
    const bool sent = std::find(offered.begin(), offered.end(), wanted) != offered.end();
    const bool decoded = std::find(ours.begin(), ours.end(), wanted) != ours.end();
    return sent && decoded ? wanted : p::Encoding::Jpeg;
}

p::Expected<std::optional<RgbaImage>, std::string> StreamDecoder::decode(
    const p::FrameHeader& header, std::span<const std::uint8_t> payload) {
    // Frame ids of one connection are consecutive; a hole is a frame the
    // server never delivered, so the next delta frame lacks its reference.
    const bool gap = mLastFrameId && header.frameId != *mLastFrameId + 1;
    mLastFrameId = header.frameId;
    const auto start = Clock::now();
    p::Expected<std::optional<RgbaImage>, std::string> result = std::optional<RgbaImage>();
    if (header.encoding == p::Encoding::H264) {
        result = decodeVideo(header, payload, gap);
    } else {
        auto image = decodeFrameImage(header, payload);
        if (image)
            result = std::optional<RgbaImage>(std::move(*image));
        else
            result = image.error();
        mLastCodec = std::string(p::toString(header.encoding));
    }
    if (result.ok() && result->has_value())
        mLastDecodeMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return result;
}

p::Expected<std::optional<RgbaImage>, std::string> StreamDecoder::decodeVideo(
    const p::FrameHeader& header, std::span<const std::uint8_t> payload, bool gap) {
    const bool keyframe = (header.flags & p::FRAME_KEYFRAME) != 0;
    if (keyframe) mAsked = false;  // the answer to a request, or the stream's start
    if (!mVideo) mVideo = std::make_unique<client::VideoDecoder>();
    // A fresh decoder refuses delta frames until the next keyframe.
    if (gap && !keyframe) mVideo = std::make_unique<client::VideoDecoder>();
    if (mVideo->awaitsKeyframe() && !keyframe) {
        streamBroke();
        return std::optional<RgbaImage>();
    }
    auto image = mVideo->decode(payload, keyframe, static_cast<int>(header.width),
                                static_cast<int>(header.height));
    if (!image) {
        streamBroke();
        return "frame " + std::to_string(header.frameId) + " (h264): " + image.error();
    }
    mLastCodec = "h264 (libavcodec)";
    return std::optional<RgbaImage>(std::move(*image));
}

void StreamDecoder::streamBroke() {
    if (mAsked) return;
    mAsked = true;
    mWantKeyframe = true;
}

bool StreamDecoder::takeKeyframeRequest() {
    if (!mWantKeyframe) return false;
    mWantKeyframe = false;
    ++mKeyframeRequests;
    return true;
}

}  // namespace obscura::native
