// screenshot {annotate} against a real obscura-server (PROTOCOL.md 4.1,
// docs/mpr.md section 11): the lossless screenshot with its checksum is the
// same with and without annotate, and the annotated copy that follows it
// (same frame id, flag annotated, no checksum) differs from it only near
// the edges and corners, where the labels, the scale bar and the method
// lines are.
#include <algorithm>
#include <chrono>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "PngPixels.h"
#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "obscura/protocol/Crc32.h"

namespace obscura {
namespace {

using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using namespace std::chrono_literals;

constexpr int SIZE = 128;

// Frames until `count` screenshot frames answering `seq` came, or the
// timeout (every frame acknowledged, as a client would; the annotated copy
// is not, it holds no window slot).
std::vector<ReceivedFrame> screenshotFrames(Client& c, std::uint32_t seq, std::size_t count,
                                            std::chrono::milliseconds timeout) {
    std::vector<ReceivedFrame> out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out.size() < count && std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(100ms);
        auto* f = item ? std::get_if<ReceivedFrame>(&*item) : nullptr;
        if (!f) continue;
        if (!(f->header.flags & p::FRAME_ANNOTATED)) c.send(p::FrameAck{0, f->header.frameId});
        if ((f->header.flags & p::FRAME_SCREENSHOT) && f->header.inputSeq == seq) out.push_back(*f);
    }
    return out;
}

TEST(AnnotatedScreenshotGLTest, TheChecksummedStillIsUnchangedAndTheCopyDiffersAtTheEdges) {
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto c = test::connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", test::SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, SIZE, SIZE});
    p::SetCamera camera = test::orbit(30.0, 20.0);
    camera.projection = p::Projection::Orthographic;  // a scale bar
    c->send(camera);

    // Without annotate: one frame, and no copy after it.
    const std::uint32_t plainSeq = c->send(p::Screenshot{});
    const auto plain = screenshotFrames(*c, plainSeq, 2, 3s);
    ASSERT_EQ(plain.size(), 1u) << "no screenshot, or a copy nobody asked for";
    ASSERT_TRUE(plain[0].header.flags & p::FRAME_CHECKSUM);

    const std::uint32_t seq = c->send(p::Screenshot{0, true});
    const auto frames = screenshotFrames(*c, seq, 2, test::SESSION_TIMEOUT);
    ASSERT_EQ(frames.size(), 2u) << "no annotated copy";
    const ReceivedFrame& still = frames[0];
    const ReceivedFrame& copy = frames[1];
    EXPECT_FALSE(still.header.flags & p::FRAME_ANNOTATED);
    ASSERT_TRUE(still.header.flags & p::FRAME_CHECKSUM);
    EXPECT_EQ(still.header.checksum, plain[0].header.checksum) << "annotate changed the still";
    EXPECT_TRUE(copy.header.flags & p::FRAME_ANNOTATED);
    EXPECT_FALSE(copy.header.flags & p::FRAME_CHECKSUM);
    EXPECT_EQ(copy.header.frameId, still.header.frameId);
    EXPECT_EQ(copy.header.encoding, p::Encoding::Png);

    const auto stillPixels = test::pngPixels(still.payload);
    const auto copyPixels = test::pngPixels(copy.payload);
    ASSERT_EQ(stillPixels.size(), static_cast<std::size_t>(SIZE) * SIZE * 4);
    ASSERT_EQ(copyPixels.size(), stillPixels.size());
    EXPECT_EQ(p::crc32(stillPixels), still.header.checksum);
    // Labels sit within 12 px of the edges' middles, the method lines and
    // the scale bar in the bottom 24 rows: the middle stays as rendered.
    int changed = 0;
    for (int y = 0; y < SIZE; ++y)
        for (int x = 0; x < SIZE; ++x) {
            const std::size_t i = (static_cast<std::size_t>(y) * SIZE + x) * 4;
            if (std::equal(&copyPixels[i], &copyPixels[i] + 4, &stillPixels[i])) continue;
            ++changed;
            const bool middle = x >= 16 && x < SIZE - 16 && y >= 16 && y < SIZE - 24;
            EXPECT_FALSE(middle) << "changed at " << x << "," << y;
        }
    EXPECT_GT(changed, 150);
    EXPECT_LT(changed, SIZE * SIZE / 6);
    EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace obscura
