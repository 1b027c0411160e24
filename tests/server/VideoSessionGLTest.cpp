// H.264 frames against a real obscura-server on loopback (PROTOCOL.md
// section 5.1): a client that lists h264 in hello gets it offered in
// welcome, receives a keyframe first and a stream it decodes, with the idle
// still in PNG; request_keyframe brings an IDR; a client that did not list
// h264 is refused it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "obscura/client/VideoDecoder.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using test::SESSION_TIMEOUT;

class VideoSessionGLTest : public test::ServerFixture {};

// hello with h264 among the encodings, the phantom open, h264 chosen.
p::Hello videoHello() {
    p::Hello hello;
    hello.encodings = {p::Encoding::H264, p::Encoding::Jpeg, p::Encoding::Png};
    return hello;
}

std::unique_ptr<Client> openVideoSession(const test::ServerProcess& server,
                                         std::string* sessionId = nullptr) {
    auto c = test::connectTo(server);
    auto welcome = c->handshake(videoHello());
    EXPECT_TRUE(welcome.ok());
    if (welcome.ok() && sessionId) *sessionId = welcome->sessionId;
    if (welcome.ok()) {
        const auto& offered = welcome->capabilities.encodings;
        EXPECT_NE(std::find(offered.begin(), offered.end(), p::Encoding::H264), offered.end());
    }
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, 96, 72});
    p::SetQuality quality;
    quality.interactiveScale = 0.5;  // 48x36
    quality.encoding = p::Encoding::H264;
    c->send(quality);
    return c;
}

// Every h264 frame a client receives, in order, through one decoder.
struct StreamWatch {
    client::VideoDecoder decoder;
    int frames = 0;
    int deltas = 0;
    bool firstWasKeyframe = false;
    std::string error;  // the first decode failure
    std::vector<std::uint8_t> lastImage;

    void see(const ReceivedFrame& f) {
        if (f.header.encoding != p::Encoding::H264) return;
        const bool key = f.header.flags & p::FRAME_KEYFRAME;
        if (frames++ == 0) firstWasKeyframe = key;
        if (!key) ++deltas;
        auto image = decoder.decode(f.payload, key, static_cast<int>(f.header.width),
                                    static_cast<int>(f.header.height));
        if (!image && error.empty()) error = image.error();
        if (image) lastImage = std::move(image->rgba);
    }
};

// The interactive frame reflecting `seq` (acking every frame on the way,
// each shown to `watch` when given).
std::optional<ReceivedFrame> interactiveFor(Client& c, std::uint32_t seq,
                                            StreamWatch* watch = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(c);
        if (!frame) return std::nullopt;
        if (watch) watch->see(*frame);
        if (frame->header.inputSeq >= seq && (frame->header.flags & p::FRAME_INTERACTIVE))
            return frame;
    }
    return std::nullopt;
}

bool nonBlank(const std::vector<std::uint8_t>& rgba) {
    for (std::size_t i = 0; i + 4 < rgba.size(); i += 4)
        if (rgba[i] != rgba[0] || rgba[i + 1] != rgba[1] || rgba[i + 2] != rgba[2]) return true;
    return false;
}

TEST_F(VideoSessionGLTest, AClientThatDecodesH264GetsAKeyframeFirstThenADecodableStream) {
    auto c = openVideoSession(*server);
    StreamWatch watch;
    for (int i = 0; i < 6; ++i) {
        const std::uint32_t seq = c->send(test::orbit(10.0 * i));
        auto frame = interactiveFor(*c, seq, &watch);
        ASSERT_TRUE(frame) << "step " << i;
        const auto& h = frame->header;
        ASSERT_EQ(h.encoding, p::Encoding::H264) << "step " << i;
        EXPECT_FALSE(h.flags & p::FRAME_CHECKSUM);
        EXPECT_EQ(h.width, 48u);
        EXPECT_EQ(h.height, 36u);
        EXPECT_EQ(watch.error, "") << "step " << i;
        EXPECT_TRUE(nonBlank(watch.lastImage)) << "step " << i;
    }
    EXPECT_TRUE(watch.firstWasKeyframe) << "the stream starts with an IDR";
    EXPECT_GT(watch.deltas, 0) << "later frames are delta frames, not all IDRs";
}

TEST_F(VideoSessionGLTest, TheIdleStillIsLosslessPng) {
    auto c = openVideoSession(*server);
    const std::uint32_t seq = c->send(test::orbit(25.0));
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    std::optional<ReceivedFrame> final;
    while (!final && std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(*c);
        ASSERT_TRUE(frame);
        if (frame->header.inputSeq >= seq && (frame->header.flags & p::FRAME_FINAL))
            final = std::move(frame);
    }
    ASSERT_TRUE(final);
    EXPECT_EQ(final->header.encoding, p::Encoding::Png);
    EXPECT_TRUE(final->header.flags & p::FRAME_CHECKSUM);
    EXPECT_EQ(final->header.width, 96u);
}

TEST_F(VideoSessionGLTest, RequestKeyframeMakesTheNextFrameAnIdr) {
    auto c = openVideoSession(*server);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(interactiveFor(*c, c->send(test::orbit(5.0 * i))));
    auto delta = interactiveFor(*c, c->send(test::orbit(20.0)));
    ASSERT_TRUE(delta);
    EXPECT_FALSE(delta->header.flags & p::FRAME_KEYFRAME);
    c->send(p::RequestKeyframe{});
    auto key = interactiveFor(*c, c->send(test::orbit(30.0)));
    ASSERT_TRUE(key);
    EXPECT_TRUE(key->header.flags & p::FRAME_KEYFRAME);
    // A decoder that saw nothing before it can start there.
    client::VideoDecoder fresh;
    EXPECT_TRUE(fresh.decode(key->payload, true, static_cast<int>(key->header.width),
                             static_cast<int>(key->header.height)));
}

TEST_F(VideoSessionGLTest, AClientThatDidNotListH264IsRefusedIt) {
    auto c = test::openSmallPhantom(*server);  // hello without encodings
    p::SetQuality quality;
    quality.encoding = p::Encoding::H264;
    const std::uint32_t seq = c->send(quality);
    auto error = test::nextError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->seq, seq);
    EXPECT_EQ(error->code, p::ErrorCode::BadValue);
    EXPECT_EQ(error->field, "encoding");
    // Its frames stay JPEG.
    auto frame = interactiveFor(*c, c->send(test::orbit(40.0)));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.encoding, p::Encoding::Jpeg);
}

TEST_F(VideoSessionGLTest, AViewerJoiningMidStreamStartsAtAKeyframe) {
    std::string id;
    auto owner = openVideoSession(*server, &id);
    StreamWatch ownerWatch;
    for (int i = 0; i < 3; ++i)
        ASSERT_TRUE(interactiveFor(*owner, owner->send(test::orbit(8.0 * i)), &ownerWatch));
    ASSERT_GT(ownerWatch.deltas, 0) << "the owner's stream is past its first IDR";
    const std::string token = test::shareToken(*owner);
    auto viewer = test::connectTo(*server);
    ASSERT_TRUE(viewer->handshake(videoHello()).ok());
    viewer->send(p::JoinSession{0, token, p::SessionRole::Viewer});
    ASSERT_TRUE(viewer->waitMessage("session_joined", SESSION_TIMEOUT));
    StreamWatch watch;
    for (int i = 0; i < 6 && watch.frames < 3; ++i) {
        ASSERT_TRUE(interactiveFor(*owner, owner->send(test::orbit(40.0 + 8.0 * i))));
        while (auto frame = viewer->waitFrame(400ms)) {
            viewer->send(p::FrameAck{0, frame->header.frameId});
            watch.see(*frame);
        }
    }
    ASSERT_GE(watch.frames, 2) << "the viewer gets the owner's h264 frames";
    EXPECT_TRUE(watch.firstWasKeyframe) << "a viewer's stream starts at an IDR";
    EXPECT_EQ(watch.error, "");
    EXPECT_TRUE(nonBlank(watch.lastImage));
}

// The config's video_* keys reach each session's encoder: with
// video_keyframe_interval 3 the stream has an IDR every third frame, unasked;
// video_encoder h264_nvenc falls back to libx264 here (no NVENC) and streams.
TEST_F(VideoSessionGLTest, ConfigKeyframeIntervalAndEncoderReachTheSessionsStream) {
    const std::string config =
        ::testing::TempDir() + "video-config-" + std::to_string(::getpid()) + ".json";
    {
        std::ofstream out(config);
        out << R"({"video_keyframe_interval": 3, "video_encoder": "h264_nvenc"})";
    }
    test::ServerProcess configured({"--config", config});
    ASSERT_TRUE(configured.ok());
    auto c = openVideoSession(configured);
    std::vector<int> keyframes;
    StreamWatch watch;
    for (int i = 0; i < 7; ++i) {
        auto frame = interactiveFor(*c, c->send(test::orbit(6.0 * i)), &watch);
        ASSERT_TRUE(frame) << "step " << i;
        ASSERT_EQ(frame->header.encoding, p::Encoding::H264);
    }
    EXPECT_EQ(watch.error, "");
    ASSERT_GE(watch.frames, 7);
    EXPECT_GE(watch.frames - watch.deltas, 3) << "an IDR every 3 frames of " << watch.frames;
    EXPECT_GT(watch.deltas, 0);
    c.reset();
    EXPECT_EQ(configured.stop(), 0);
    std::remove(config.c_str());
}

// A viewer whose own hello did not list h264 never gets video: it gets a
// JPEG copy of each of the owner's interactive frames (the same input, the
// same size), while the owner's stream stays h264.
TEST_F(VideoSessionGLTest, AViewerWithoutH264GetsJpegCopiesOfTheOwnersVideo) {
    auto owner = openVideoSession(*server);
    ASSERT_TRUE(interactiveFor(*owner, owner->send(test::orbit(5.0))));
    const std::string token = test::shareToken(*owner);
    auto viewer = test::connectTo(*server);
    ASSERT_TRUE(viewer->handshake().ok());  // hello without encodings: raw, jpeg, png
    viewer->send(p::JoinSession{0, token, p::SessionRole::Viewer});
    ASSERT_TRUE(viewer->waitMessage("session_joined", SESSION_TIMEOUT));
    int ownerVideo = 0;
    int viewerJpeg = 0;
    std::vector<p::Encoding> viewerEncodings;
    for (int i = 0; i < 6 && viewerJpeg < 3; ++i) {
        auto frame = interactiveFor(*owner, owner->send(test::orbit(20.0 + 8.0 * i)));
        ASSERT_TRUE(frame);
        if (frame->header.encoding == p::Encoding::H264) ++ownerVideo;
        while (auto seen = viewer->waitFrame(400ms)) {
            viewer->send(p::FrameAck{0, seen->header.frameId});
            viewerEncodings.push_back(seen->header.encoding);
            if (seen->header.encoding != p::Encoding::Jpeg) continue;
            EXPECT_TRUE(seen->header.flags & p::FRAME_INTERACTIVE);
            EXPECT_FALSE(seen->header.flags & p::FRAME_KEYFRAME);
            EXPECT_EQ(seen->header.width, 48u);
            auto image = client::decodeJpeg(seen->payload);
            ASSERT_TRUE(image) << image.error();
            EXPECT_EQ(image->width, 48);
            EXPECT_TRUE(nonBlank(image->rgba));
            ++viewerJpeg;
        }
    }
    EXPECT_GE(ownerVideo, 3) << "the owner's stream stays h264";
    EXPECT_GE(viewerJpeg, 2) << "the viewer gets the interactive frames as JPEG";
    EXPECT_EQ(std::count(viewerEncodings.begin(), viewerEncodings.end(), p::Encoding::H264), 0)
        << "no h264 to a viewer that did not list it";
}

}  // namespace
}  // namespace obscura
