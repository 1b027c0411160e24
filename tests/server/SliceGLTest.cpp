// Long frames in slices (FrameScheduler.h rule 5, docs/server.md "Many
// users"): a 1024^2 phong screenshot is drawn as bands of rows within the
// slice budget, a light client's interactive frames come between the bands,
// and the pixels are exactly those of a server that never slices (the
// screenshot's checksum).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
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

// A client of demo:phantom:64 in a size^2 viewport (1024^2 phong unless
// told), its final frame received.
std::unique_ptr<Client> openLargeViewport(const ServerProcess& server,
                                          const std::string& methodName = "phong",
                                          std::uint32_t size = 1024) {
    auto c = test::connectTo(server);
    EXPECT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:64"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    p::SetMethod method;
    method.name = methodName;
    c->send(method);
    c->send(p::SetViewport{0, size, size});
    c->send(test::orbit(35.0));
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(*c, 1s);
        if (frame && (frame->header.flags & p::FRAME_FINAL) && frame->header.width == size) break;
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

// The screenshot of `method` at `size` from a server that never slices
// (slice_budget_ms -1) has the sliced server's checksum, and its longest
// turn on the render thread is its longest frame.
void expectTheUnslicedScreenshot(std::uint32_t slicedChecksum, const std::string& method,
                                 std::uint32_t size, const char* differs) {
    TempConfig whole(nlohmann::json{{"slice_budget_ms", -1}});
    ServerProcess server({"--config", whole.path()});
    ASSERT_TRUE(server.ok());
    auto heavy = openLargeViewport(server, method, size);
    const ScreenshotRun run = takeScreenshot(*heavy, nullptr);
    ASSERT_TRUE(run.screenshot);
    EXPECT_EQ(run.screenshot->header.checksum, slicedChecksum) << differs;
    EXPECT_EQ(run.stats.sliceMaxUs, run.stats.renderP95Us);
    EXPECT_EQ(server.stop(), 0);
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
        std::printf(
            "phong 1024^2 screenshot: slice p95 %u us, max %u us, render p95 %u us, %d light "
            "frames meanwhile\n",
            run.stats.sliceP95Us, run.stats.sliceMaxUs, run.stats.renderP95Us, run.lightFrames);
        // Slices, not one draw: the turns on the render thread are a small
        // share of the whole screenshot (its four passes took 3.5 s here in
        // turns of 26 ms p95, 34 ms at most), and even the longest (the
        // first, which builds the structures) is a fraction of it. Shares
        // of one run, not times: a CI machine busy with other GL tests once
        // read a slice p95 of 96 ms, which a bound on the budget failed.
        EXPECT_GT(run.stats.sliceP95Us, 0u);
        EXPECT_LT(run.stats.sliceP95Us * 16, run.stats.renderP95Us)
            << "slices of p95 " << run.stats.sliceP95Us << " us for a screenshot of "
            << run.stats.renderP95Us << " us";
        EXPECT_LT(run.stats.sliceMaxUs * 4, run.stats.renderP95Us);
        // The light client was served between the slices.
        // (412 here on a 2-core llvmpipe host; drawn in one piece, a handful.)
        EXPECT_GE(run.lightFrames, 20) << "the light client waited for the whole screenshot";
        EXPECT_EQ(server.stop(), 0);
    }
    // The same screenshot from a server that never slices: the same pixels.
    expectTheUnslicedScreenshot(*slicedChecksum, "phong", 1024,
                                "the bands put together differ from the whole frame");
}

// mdos composites slice after slice over every pixel, so it is sliced by
// ranges of its sweep rather than bands (docs/server.md "Many users"): the
// screenshot takes many turns within the budget, the light client is
// served between them, and the pixels are those of a server that never
// slices. 512^2: about 6 s drawn whole on a 2-core llvmpipe host, some
// 25 ms a slice of the sweep, so its slices are cut into bands of rows too
// (slice p95 26 ms, max 46 ms here; drawn whole, one turn of 6.1 s).
constexpr std::uint32_t MDOS_SIZE = 512;

TEST(SliceGLTest, LongMdosScreenshotIsDrawnInBoundedSweepRangesWithTheSamePixels) {
    TempConfig sliced(nlohmann::json{{"slice_budget_ms", SLICE_BUDGET_MS}});
    std::optional<std::uint32_t> slicedChecksum;
    {
        ServerProcess server({"--config", sliced.path()});
        ASSERT_TRUE(server.ok());
        auto heavy = openLargeViewport(server, "mdos", MDOS_SIZE);
        auto light = test::openSmallPhantom(server);
        ASSERT_TRUE(test::nextAckedFrame(*light));
        const ScreenshotRun run = takeScreenshot(*heavy, light.get());
        ASSERT_TRUE(run.screenshot) << "no screenshot";
        ASSERT_TRUE(run.screenshot->header.flags & p::FRAME_CHECKSUM);
        EXPECT_EQ(run.screenshot->header.width, MDOS_SIZE);
        slicedChecksum = run.screenshot->header.checksum;
        std::printf(
            "mdos %u^2 screenshot: slice p95 %u us, max %u us, render p95 %u us, %d light "
            "frames meanwhile\n",
            MDOS_SIZE, run.stats.sliceP95Us, run.stats.sliceMaxUs, run.stats.renderP95Us,
            run.lightFrames);
        // As for bands: the turns a small share of the whole screenshot,
        // the longest a fraction of it.
        EXPECT_GT(run.stats.sliceP95Us, 0u);
        EXPECT_LT(run.stats.sliceP95Us * 16, run.stats.renderP95Us)
            << "ranges of p95 " << run.stats.sliceP95Us << " us for a screenshot of "
            << run.stats.renderP95Us << " us";
        EXPECT_LT(run.stats.sliceMaxUs * 4, run.stats.renderP95Us)
            << "slice max " << run.stats.sliceMaxUs << " us";
        // (263 here on a 2-core llvmpipe host; drawn whole, 36: those before
        // and after the one long turn.)
        EXPECT_GE(run.lightFrames, 100) << "the light client waited for the whole screenshot";
        EXPECT_EQ(server.stop(), 0);
    }
    expectTheUnslicedScreenshot(*slicedChecksum, "mdos", MDOS_SIZE,
                                "the sweep's ranges differ from the whole frame");
}

// Not a test: the measurement of docs/server.md ("Many users on one render
// thread"), run by hand with --gtest_also_run_disabled_tests against the
// server binary built (the default slice budget). The final frame of a
// 2048^2 mdos view of demo:chest-ct (still_quality 0.5: half the slices, to
// keep the run short on a shared host), a light client turning its camera
// meanwhile; from the heavy client's interactive frame to its final one.
TEST(SliceGLTest, DISABLED_MeasureMdosStill2048OnChestCt) {
    ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto light = test::openSmallPhantom(server);
    ASSERT_TRUE(test::nextAckedFrame(*light));
    auto heavy = test::connectTo(server);
    ASSERT_TRUE(heavy->handshake().ok());
    heavy->send(p::OpenDataset{0, "demo:chest-ct"});
    ASSERT_TRUE(heavy->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    p::SetMethod method;
    method.name = "mdos";
    heavy->send(method);
    p::SetQuality quality;
    quality.interactiveScale = 0.125;
    quality.stillQuality = 0.5;
    heavy->send(quality);
    heavy->send(p::SetViewport{0, 2048, 2048});
    const std::uint32_t moved = heavy->send(test::orbit(35.0));
    std::optional<std::chrono::steady_clock::time_point> start;
    bool final = false;
    int lightFrames = 0;
    double azimuth = 0.0;
    const auto deadline = std::chrono::steady_clock::now() + 600s;
    while (!final && std::chrono::steady_clock::now() < deadline) {
        if (auto item = heavy->receive(1ms)) {
            if (auto* f = std::get_if<ReceivedFrame>(&*item)) {
                heavy->send(p::FrameAck{0, f->header.frameId});
                const bool current = f->header.inputSeq >= moved;
                if (current && (f->header.flags & p::FRAME_INTERACTIVE) && !start)
                    start = std::chrono::steady_clock::now();
                final = current && (f->header.flags & p::FRAME_FINAL) && f->header.width == 2048;
            } else if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
                if (auto* e = std::get_if<p::ErrorMessage>(m)) {
                    std::printf("heavy: error %s\n", e->message.c_str());
                    std::fflush(stdout);
                }
            }
        }
        while (auto item = light->receive(0ms)) {
            auto* frame = std::get_if<ReceivedFrame>(&*item);
            if (!frame) continue;
            light->send(p::FrameAck{0, frame->header.frameId});
            if (!(frame->header.flags & p::FRAME_INTERACTIVE)) continue;
            if (start) ++lightFrames;
            azimuth = std::fmod(azimuth + 3.0, 360.0);
            light->send(test::orbit(azimuth));
        }
    }
    ASSERT_TRUE(final && start);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
    heavy->send(p::GetStats{});
    p::SessionStats stats;
    if (auto m = heavy->waitMessage("stats", SESSION_TIMEOUT))
        if (auto* st = std::get_if<p::Stats>(&*m); st && st->session) stats = *st->session;
    std::printf(
        "mdos 2048^2 chest-ct final frame: %.1f s in all, slice max %u us, p95 %u us, "
        "render p95 %u us; %d light frames meanwhile (%.1f/s)\n",
        seconds, stats.sliceMaxUs, stats.sliceP95Us, stats.renderP95Us, lightFrames,
        lightFrames / seconds);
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

// The slice p95 of a 256^2 reference-ao refined for four seconds on a
// server with `config`, and how many progressive frames it sent; nothing
// where the server or the session did not start.
struct ReferenceRun {
    std::uint32_t sliceP95Us = 0;
    int progressive = 0;
};

std::optional<ReferenceRun> refineReference(const nlohmann::json& config) {
    TempConfig file(config);
    ServerProcess server({"--config", file.path()});
    if (!server.ok()) return std::nullopt;
    auto c = test::connectTo(server);
    if (!c->handshake().ok()) return std::nullopt;
    c->send(p::OpenDataset{0, "demo:phantom:64"});
    if (!c->waitMessage("dataset_opened", SESSION_TIMEOUT)) return std::nullopt;
    p::SetMethod method;
    method.name = "reference-ao";
    method.parameters = {{"samplesPerFrame", 1}, {"samples", 4096}};
    c->send(method);
    c->send(p::SetViewport{0, 256, 256});
    c->send(test::orbit(35.0));
    ReferenceRun run;
    const auto until = std::chrono::steady_clock::now() + 4s;
    while (std::chrono::steady_clock::now() < until)
        if (auto frame = test::nextAckedFrame(*c, 1s);
            frame && (frame->header.flags & p::FRAME_PROGRESSIVE))
            ++run.progressive;
    c->send(p::GetStats{});
    if (auto m = c->waitMessage("stats", SESSION_TIMEOUT))
        if (auto* stats = std::get_if<p::Stats>(&*m); stats && stats->session)
            run.sliceP95Us = stats->session->sliceP95Us;
    EXPECT_EQ(server.stop(), 0);
    return run;
}

// A reference method bands its own batches by a count of steps; the render
// service turns its slice budget into steps from the session's measured
// cost (MethodBands.h), so refinement of a 256^2 reference-ao keeps to the
// budget too. With the steps alone (the default stepsPerFrame) a batch of
// this frame is one band: the sliced turns are compared with those of a
// server that never slices, in the same run, not with a time that a busy
// machine overruns.
TEST(SliceGLTest, ReferenceBandsKeepToTheSliceBudget) {
    const auto sliced = refineReference({{"slice_budget_ms", SLICE_BUDGET_MS}});
    const auto whole = refineReference({{"slice_budget_ms", -1}});
    ASSERT_TRUE(sliced && whole) << "a server or its session did not start";
    std::printf("reference-ao 256^2: band p95 %u us sliced, %u us whole\n", sliced->sliceP95Us,
                whole->sliceP95Us);
    EXPECT_GT(sliced->sliceP95Us, 0u);
    EXPECT_LT(sliced->sliceP95Us * 4, whole->sliceP95Us) << "the bands were not cut to the budget";
    EXPECT_GE(sliced->progressive, 2) << "refinement made no progress";
}

}  // namespace
}  // namespace obscura
