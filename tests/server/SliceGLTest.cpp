// Long frames in slices (FrameScheduler.h rule 5, docs/server.md "Many
// users"): a 1024^2 phong screenshot is drawn as bands of rows within the
// slice budget, a light client's interactive frames come between the bands,
// and the pixels are exactly those of a server that never slices (the
// screenshot's checksum).
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "SessionTestSupport.h"
#include "TempConfig.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using test::ServerProcess;
using test::SESSION_TIMEOUT;
using test::TempConfig;

constexpr int SLICE_BUDGET_MS = 20;

// A client of demo:phantom:64 in a 1024^2 viewport (phong unless told), its
// final frame received.
std::unique_ptr<Client> openLargeViewport(const ServerProcess& server,
                                          const std::string& methodName = "phong") {
    auto c = test::connectTo(server);
    EXPECT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:64"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    p::SetMethod method;
    method.name = methodName;
    c->send(method);
    c->send(p::SetViewport{0, 1024, 1024});
    c->send(test::orbit(35.0));
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(*c, 1s);
        if (frame && (frame->header.flags & p::FRAME_FINAL) && frame->header.width == 1024) break;
    }
    return c;
}

struct ScreenshotRun {
    std::optional<ReceivedFrame> screenshot;
    int lightFrames = 0;  // the light client's interactive frames while it was drawn
    p::SessionStats stats;
};

// The heavy client asks for a screenshot; the light client (if any) turns
// its camera after every frame until the screenshot arrives.
ScreenshotRun takeScreenshot(Client& heavy, Client* light) {
    ScreenshotRun run;
    double azimuth = 0.0;
    if (light) light->send(test::orbit(azimuth));
    const std::uint32_t seq = heavy.send(p::Screenshot{});
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (!run.screenshot && std::chrono::steady_clock::now() < deadline) {
        if (auto item = heavy.receive(light ? 1ms : 100ms)) {
            if (auto* f = std::get_if<ReceivedFrame>(&*item)) {
                heavy.send(p::FrameAck{0, f->header.frameId});
                if ((f->header.flags & p::FRAME_SCREENSHOT) && f->header.inputSeq >= seq)
                    run.screenshot = *f;
            }
        }
        if (!light) continue;
        while (auto item = light->receive(0ms)) {
            auto* frame = std::get_if<ReceivedFrame>(&*item);
            if (!frame) continue;
            light->send(p::FrameAck{0, frame->header.frameId});
            if (!(frame->header.flags & p::FRAME_INTERACTIVE)) continue;
            ++run.lightFrames;
            azimuth = std::fmod(azimuth + 3.0, 360.0);
            light->send(test::orbit(azimuth));
        }
    }
    heavy.send(p::GetStats{});
    if (auto m = heavy.waitMessage("stats", SESSION_TIMEOUT))
        if (auto* s = std::get_if<p::Stats>(&*m); s && s->session) run.stats = *s->session;
    return run;
}

TEST(SliceGLTest, LongScreenshotIsDrawnInBoundedSlicesWithTheSamePixels) {
    TempConfig sliced(nlohmann::json{{"slice_budget_ms", SLICE_BUDGET_MS}});
    std::optional<std::uint32_t> slicedChecksum;
    {
        ServerProcess server({"--config", sliced.path()});
        ASSERT_TRUE(server.ok());
        auto heavy = openLargeViewport(server);
        auto light = test::openSmallPhantom(server);
        ASSERT_TRUE(test::nextAckedFrame(*light));
        const ScreenshotRun run = takeScreenshot(*heavy, light.get());
        ASSERT_TRUE(run.screenshot) << "no screenshot";
        ASSERT_TRUE(run.screenshot->header.flags & p::FRAME_CHECKSUM);
        EXPECT_EQ(run.screenshot->header.width, 1024u);
        EXPECT_EQ(run.screenshot->header.height, 1024u);
        slicedChecksum = run.screenshot->header.checksum;
        // Slices, not one draw: the turns on the render thread keep to the
        // budget but for a stated tolerance (p95 within 4x: the cost model
        // learns from the slices before, rows differ in cost, and the
        // machine may be busy), and even the longest (the first, which
        // builds the structures) is a fraction of the whole screenshot.
        EXPECT_GT(run.stats.sliceP95Us, 0u);
        EXPECT_LE(run.stats.sliceP95Us, 4u * SLICE_BUDGET_MS * 1000u)
            << "slices overran the budget; render p95 " << run.stats.renderP95Us << " us";
        EXPECT_LT(run.stats.sliceMaxUs * 4, run.stats.renderP95Us);
        // The light client was served between the slices.
        // (239 here on a 2-core llvmpipe host; drawn in one piece, a handful.)
        EXPECT_GE(run.lightFrames, 20) << "the light client waited for the whole screenshot";
        EXPECT_EQ(server.stop(), 0);
    }
    // The same screenshot from a server that never slices: the same pixels.
    TempConfig whole(nlohmann::json{{"slice_budget_ms", -1}});
    ServerProcess server({"--config", whole.path()});
    ASSERT_TRUE(server.ok());
    auto heavy = openLargeViewport(server);
    const ScreenshotRun run = takeScreenshot(*heavy, nullptr);
    ASSERT_TRUE(run.screenshot);
    EXPECT_EQ(run.screenshot->header.checksum, *slicedChecksum)
        << "the bands put together differ from the whole frame";
    // Unsliced, the longest turn on the render thread is the longest frame.
    EXPECT_EQ(run.stats.sliceMaxUs, run.stats.renderP95Us);
    EXPECT_EQ(server.stop(), 0);
}

// mdos composites slice after slice over every pixel, so it is sliced by
// ranges of its sweep rather than bands (docs/server.md "Many users"): the
// screenshot takes many turns within the budget, the light client is
// served between them, and the pixels are those of a server that never
// slices.
TEST(SliceGLTest, LongMdosScreenshotIsDrawnInBoundedSweepRangesWithTheSamePixels) {
    TempConfig sliced(nlohmann::json{{"slice_budget_ms", SLICE_BUDGET_MS}});
    std::optional<std::uint32_t> slicedChecksum;
    {
        ServerProcess server({"--config", sliced.path()});
        ASSERT_TRUE(server.ok());
        auto heavy = openLargeViewport(server, "mdos");
        auto light = test::openSmallPhantom(server);
        ASSERT_TRUE(test::nextAckedFrame(*light));
        const ScreenshotRun run = takeScreenshot(*heavy, light.get());
        ASSERT_TRUE(run.screenshot) << "no screenshot";
        ASSERT_TRUE(run.screenshot->header.flags & p::FRAME_CHECKSUM);
        EXPECT_EQ(run.screenshot->header.width, 1024u);
        slicedChecksum = run.screenshot->header.checksum;
        // The same tolerance as for bands (p95 within 4x the budget), and
        // the longest turn a fraction of the whole screenshot.
        EXPECT_GT(run.stats.sliceP95Us, 0u);
        EXPECT_LE(run.stats.sliceP95Us, 4u * SLICE_BUDGET_MS * 1000u)
            << "ranges overran the budget; render p95 " << run.stats.renderP95Us << " us";
        EXPECT_LT(run.stats.sliceMaxUs * 4, run.stats.renderP95Us)
            << "slice max " << run.stats.sliceMaxUs << " us";
        EXPECT_GE(run.lightFrames, 20) << "the light client waited for the whole screenshot";
        EXPECT_EQ(server.stop(), 0);
    }
    TempConfig whole(nlohmann::json{{"slice_budget_ms", -1}});
    ServerProcess server({"--config", whole.path()});
    ASSERT_TRUE(server.ok());
    auto heavy = openLargeViewport(server, "mdos");
    const ScreenshotRun run = takeScreenshot(*heavy, nullptr);
    ASSERT_TRUE(run.screenshot);
    EXPECT_EQ(run.screenshot->header.checksum, *slicedChecksum)
        << "the sweep's ranges differ from the whole frame";
    EXPECT_EQ(run.stats.sliceMaxUs, run.stats.renderP95Us);
    EXPECT_EQ(server.stop(), 0);
}

// A screenshot asked for while the final frame is still being drawn in
// slices is drawn once that frame is done, and answered.
TEST(SliceGLTest, AScreenshotAskedDuringASlicedFinalFrameIsAnswered) {
    TempConfig sliced(nlohmann::json{{"slice_budget_ms", SLICE_BUDGET_MS}});
    ServerProcess server({"--config", sliced.path()});
    ASSERT_TRUE(server.ok());
    auto c = openLargeViewport(server);
    const std::uint32_t moved = c->send(test::orbit(50.0));
    // The interactive frame of the move, then the final one begins (after
    // the idle time) and takes a few dozen slices at this size.
    bool interactive = false;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (!interactive && std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(*c, 1s);
        interactive = frame && frame->header.inputSeq >= moved &&
                      (frame->header.flags & p::FRAME_INTERACTIVE);
    }
    ASSERT_TRUE(interactive);
    std::this_thread::sleep_for(300ms);
    const ScreenshotRun run = takeScreenshot(*c, nullptr);
    ASSERT_TRUE(run.screenshot) << "the screenshot was never answered";
    EXPECT_EQ(run.screenshot->header.width, 1024u);
    EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace obscura
