// StreamDecoder's CPU-only rules: what the hello lists, the fallback to JPEG
// where h264 is not possible, and the skips of a stream that has no keyframe
// yet (the decoding itself runs against a real server in
// NativeClientGLTest.StreamDecoderAsksForAKeyframeAfterAGapAndRecovers).
#include <gtest/gtest.h>

#include <algorithm>

#include "StreamDecoder.h"

namespace obscura::native {
namespace {

namespace p = protocol;

TEST(StreamDecoder, HelloListsH264WhenTheDecoderOpens) {
    const auto ours = decodableEncodings();
    ASSERT_TRUE(client::VideoDecoder::available()) << "Debian's libavcodec decodes H.264";
    EXPECT_EQ(ours.front(), p::Encoding::H264);
    for (p::Encoding e : {p::Encoding::Jpeg, p::Encoding::Png, p::Encoding::Raw})
        EXPECT_NE(std::find(ours.begin(), ours.end(), e), ours.end());
}

TEST(StreamDecoder, FallsBackToJpegWhereTheServerSendsNoH264) {
    const std::vector<p::Encoding> old{p::Encoding::Jpeg, p::Encoding::Png, p::Encoding::Raw};
    EXPECT_EQ(usableEncoding(p::Encoding::H264, old), p::Encoding::Jpeg);
    EXPECT_EQ(usableEncoding(p::Encoding::Png, old), p::Encoding::Png);
    auto video = old;
    video.push_back(p::Encoding::H264);
    EXPECT_EQ(usableEncoding(p::Encoding::H264, video), p::Encoding::H264);
}

TEST(StreamDecoder, DeltaFramesBeforeTheFirstKeyframeAreSkippedAskingOnce) {
    StreamDecoder decoder;
    p::FrameHeader h;
    h.encoding = p::Encoding::H264;
    h.width = 16;
    h.height = 16;
    const std::vector<std::uint8_t> payload{0, 0, 0, 1, 0x41, 0x9a};
    for (std::uint32_t id = 1; id <= 3; ++id) {
        h.frameId = id;
        auto result = decoder.decode(h, payload);
        ASSERT_TRUE(result.ok());
        EXPECT_FALSE(result->has_value()) << "frame " << id;
        EXPECT_EQ(decoder.takeKeyframeRequest(), id == 1) << "frame " << id;
    }
    EXPECT_EQ(decoder.keyframeRequests(), 1u);
}

TEST(StreamDecoder, AnUndecodableFrameOfAnotherEncodingIsAnError) {
    StreamDecoder decoder;
    p::FrameHeader h;
    h.encoding = p::Encoding::Jpeg;
    h.width = 8;
    h.height = 8;
    h.frameId = 1;
    auto result = decoder.decode(h, std::vector<std::uint8_t>(32, 7));
    EXPECT_FALSE(result.ok());
    EXPECT_FALSE(decoder.takeKeyframeRequest()) << "only a broken h264 stream asks";
}

}  // namespace
}  // namespace obscura::native
