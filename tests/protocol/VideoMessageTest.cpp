// Video streaming (PROTOCOL.md section 5.1): hello.encodings, the h264
// encoding value and keyframe flag of the frame header, request_keyframe.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "DecoderTestSupport.h"
#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/FrameHeader.h"

namespace obscura::protocol {
namespace {

using test::clientOk;
using E = ErrorCode;

Hello helloFrom(const std::string& encodings) {
    const auto m =
        clientOk(R"({"type":"hello","seq":1,"protocol_version":1,"encodings":)" + encodings + "}");
    return std::holds_alternative<Hello>(m) ? std::get<Hello>(m) : Hello{};
}

TEST(VideoMessages, HelloListsTheEncodingsTheClientDecodes) {
    const Hello hello = helloFrom(R"(["h264","jpeg"])");
    EXPECT_EQ(hello.encodings, (std::vector<Encoding>{Encoding::H264, Encoding::Jpeg}));
}

TEST(VideoMessages, HelloWithoutEncodingsMeansAnOlderClient) {
    const auto m = clientOk(R"({"type":"hello","seq":1,"protocol_version":1})");
    ASSERT_TRUE(std::holds_alternative<Hello>(m));
    EXPECT_TRUE(std::get<Hello>(m).encodings.empty());
}

TEST(VideoMessages, HelloSkipsEncodingsThisVersionDoesNotKnowAndDuplicates) {
    const Hello hello = helloFrom(R"(["av1","h264","h264","vp9"])");
    EXPECT_EQ(hello.encodings, std::vector<Encoding>{Encoding::H264});
}

TEST(VideoMessages, HelloEncodingsAreBounded) {
    std::string many = "[";
    for (int i = 0; i < 17; ++i) many += std::string(i ? "," : "") + "\"jpeg\"";
    many += "]";
    EXPECT_CLIENT_REFUSED(
        R"({"type":"hello","seq":1,"protocol_version":1,"encodings":)" + many + "}", E::TooLarge,
        "encodings");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":1,"protocol_version":1,"encodings":"h264"})",
                          E::BadValue, "encodings");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":1,"protocol_version":1,"encodings":[7]})",
                          E::BadValue, "encodings[0]");
}

TEST(VideoMessages, HelloEncodingsRoundTrip) {
    Hello hello{3, 1, 1, "cli", {"views"}, {Encoding::H264, Encoding::Png}};
    const auto back = decodeClientMessage(encodeClientMessage(hello));
    ASSERT_TRUE(back);
    EXPECT_EQ(std::get<Hello>(back->message), hello);
}

TEST(VideoMessages, SetQualityAcceptsH264) {
    const auto m = clientOk(R"({"type":"set_quality","seq":2,"encoding":"h264"})");
    ASSERT_TRUE(std::holds_alternative<SetQuality>(m));
    EXPECT_EQ(std::get<SetQuality>(m).encoding, Encoding::H264);
}

TEST(VideoMessages, RequestKeyframeDecodes) {
    const auto m = clientOk(R"({"type":"request_keyframe","seq":9})");
    ASSERT_TRUE(std::holds_alternative<RequestKeyframe>(m));
    EXPECT_EQ(std::get<RequestKeyframe>(m).seq, 9u);
}

FrameHeader videoHeader() {
    FrameHeader h;
    h.frameId = 5;
    h.width = 535;  // odd: the coded picture is padded, the header is the shown size
    h.height = 430;
    h.encoding = Encoding::H264;
    h.flags = FRAME_INTERACTIVE | FRAME_KEYFRAME;
    return h;
}

TEST(VideoFrameHeader, H264KeyframeRoundTripsAtByte24And25) {
    const std::vector<std::uint8_t> payload{0, 0, 0, 1, 0x67, 0x42};
    const auto bytes = encodeFrame(videoHeader(), payload);
    EXPECT_EQ(bytes[24], 3);
    EXPECT_EQ(bytes[25], FRAME_INTERACTIVE | FRAME_KEYFRAME);
    const auto decoded = decodeFrame(bytes);
    ASSERT_TRUE(decoded) << decoded.error().message;
    EXPECT_EQ(decoded->header.encoding, Encoding::H264);
    EXPECT_TRUE(decoded->header.flags & FRAME_KEYFRAME);
    EXPECT_EQ(decoded->payload.size(), payload.size());
}

TEST(VideoFrameHeader, RefusesAChecksumOnVideo) {
    FrameHeader h = videoHeader();
    h.flags |= FRAME_CHECKSUM;
    const auto decoded = decodeFrame(encodeFrame(h, std::vector<std::uint8_t>(8, 0)));
    ASSERT_FALSE(decoded);
    EXPECT_EQ(decoded.error().field, "flags");
}

TEST(VideoFrameHeader, RefusesTheEncodingAfterH264) {
    auto bytes = encodeFrame(videoHeader(), std::vector<std::uint8_t>(8, 0));
    bytes[24] = 4;
    const auto decoded = decodeFrame(bytes);
    ASSERT_FALSE(decoded);
    EXPECT_EQ(decoded.error().field, "encoding");
}

}  // namespace
}  // namespace obscura::protocol
