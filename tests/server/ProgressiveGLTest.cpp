// Progressive streaming against a real obscura-server (PROTOCOL.md
// "Progressive frames"): an idle session with reference-ao keeps receiving
// refinement frames with more samples and less error until a final one;
// input restarts the accumulation; flow control and other sessions hold.
#include <chrono>
#include <cstdlib>
#include <deque>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "PngPixels.h"
#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "TempConfig.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using test::SESSION_TIMEOUT;

struct Pass {
    p::FrameHeader header;
    p::Progress progress;
    std::vector<std::uint8_t> payload;
};

p::SetMethod referenceAo(int samplesPerFrame, int samples) {
    p::SetMethod m;
    m.name = "reference-ao";
    m.parameters = {{"samplesPerFrame", samplesPerFrame}, {"samples", samples}};
    return m;
}

// Frames reflecting input `seq` up to and including the first final one,
// each acknowledged; progressive ones paired with the progress sent before.
std::vector<Pass> passesUntilFinal(Client& c, std::uint32_t seq, int maxFrames = 200) {
    std::vector<Pass> passes;
    std::map<std::uint32_t, p::Progress> progress;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    int frames = 0;
    while (std::chrono::steady_clock::now() < deadline && frames < maxFrames) {
        auto item = c.receive(SESSION_TIMEOUT);
        if (!item) break;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->frameId)
                progress[*pr->frameId] = *pr;
            continue;
        }
        auto* frame = std::get_if<ReceivedFrame>(&*item);
        if (!frame) continue;
        ++frames;
        c.send(p::FrameAck{0, frame->header.frameId});
        if (frame->header.inputSeq < seq) continue;
        if (frame->header.flags & p::FRAME_PROGRESSIVE) {
            auto it = progress.find(frame->header.frameId);
            EXPECT_NE(it, progress.end()) << "no progress before frame " << frame->header.frameId;
            if (it == progress.end()) break;
            passes.push_back({frame->header, it->second, frame->payload});
        }
        if (frame->header.flags & p::FRAME_FINAL) break;
    }
    return passes;
}

class ProgressiveGLTest : public test::ServerFixture {};

// A batch too costly for one frame is drawn in bands of rows on successive
// turns (stepsPerFrame); the frames in the middle of a batch are kept back,
// but for the first one: the client gets one frame per completed batch.
TEST_F(ProgressiveGLTest, ABatchDrawnInBandsIsSentOnceComplete) {
    auto c = test::openSmallPhantom(*server);
    p::SetMethod method = referenceAo(4, 12);
    method.parameters["stepsPerFrame"] = 65536;  // the minimum: about 12 bands at 64^2
    c->send(method);
    const std::uint32_t seq = c->send(test::orbit(30.0));
    const auto passes = passesUntilFinal(*c, seq);
    ASSERT_GE(passes.size(), 2u);
    // The first band of the first batch, then the three batches.
    EXPECT_LE(passes.size(), 4u) << "frames in the middle of a batch were sent";
    for (std::size_t i = 0; i < passes.size(); ++i) {
        EXPECT_EQ(passes[i].header.pass, i);
        if (i == 0) continue;
        ASSERT_TRUE(passes[i].progress.samples && passes[i - 1].progress.samples);
        EXPECT_GT(*passes[i].progress.samples, *passes[i - 1].progress.samples) << "pass " << i;
    }
    EXPECT_EQ(passes.back().progress.samples.value_or(0), 12u);
    EXPECT_TRUE(passes.back().header.flags & p::FRAME_FINAL);
    EXPECT_EQ(passes.back().header.passCount, passes.size());
}

// Refinement pass by pass; each batch whole (no slice budget, so the
// render service does not split a batch that outruns one into bands: that
// is ABatchDrawnInBandsIsSentOnceComplete).
TEST(ProgressiveWholeBatchGLTest, RefinesUntilConvergedThenRestartsOnCameraChange) {
    test::TempConfig whole(nlohmann::json{{"slice_budget_ms", -1}});
    auto server =
        std::make_unique<test::ServerProcess>(std::vector<std::string>{"--config", whole.path()});
    ASSERT_TRUE(server->ok());
    auto c = test::openSmallPhantom(*server);
    c->send(referenceAo(4, 24));
    const std::uint32_t seq = c->send(test::orbit(30.0));
    const auto passes = passesUntilFinal(*c, seq);
    // 4 samples per pass up to the method's target of 24: six passes.
    std::string seen;
    for (const Pass& pass : passes)
        seen += " " + std::to_string(pass.progress.samples.value_or(0)) + "/" +
                std::to_string(pass.progress.standardError.value_or(-1.0));
    ASSERT_EQ(passes.size(), 6u) << "samples/standard_error:" << seen;
    for (std::size_t i = 0; i < passes.size(); ++i) {
        const Pass& pass = passes[i];
        EXPECT_EQ(pass.header.pass, i);
        EXPECT_EQ(pass.header.width, 64u) << "refinement is at full resolution";
        EXPECT_EQ(pass.progress.taskId, 0u);
        ASSERT_TRUE(pass.progress.samples);
        EXPECT_EQ(*pass.progress.samples, 4u * (i + 1));
        const bool last = i + 1 == passes.size();
        EXPECT_EQ((pass.header.flags & p::FRAME_FINAL) != 0, last) << "pass " << i;
        EXPECT_EQ(pass.header.passCount, last ? passes.size() : 0u);
        // The error needs two batches to be estimated.
        EXPECT_EQ(pass.progress.standardError.has_value(), i >= 1) << "pass " << i;
    }
    const double firstError = *passes[1].progress.standardError;
    const double lastError = *passes.back().progress.standardError;
    EXPECT_GT(firstError, 0.0);
    // 2 -> 6 batches: the standard error of a mean falls like 1/sqrt(n)
    // (sqrt(3) here); demand clearly less, not the exact ratio.
    EXPECT_LT(lastError, 0.8 * firstError);
    EXPECT_DOUBLE_EQ(passes.back().progress.fraction, 1.0);
    auto image = client::decodeJpeg(passes.back().payload);
    ASSERT_TRUE(image.ok()) << image.error();
    EXPECT_EQ(image->width, 64);

    // Converged: no more frames for an idle session.
    EXPECT_FALSE(c->waitFrame(600ms).has_value());

    // A camera change restarts the accumulation at one pass of samples.
    const std::uint32_t moved = c->send(test::orbit(60.0));
    const auto restarted = passesUntilFinal(*c, moved, 3);
    ASSERT_FALSE(restarted.empty());
    EXPECT_EQ(restarted.front().header.pass, 0u);
    EXPECT_EQ(*restarted.front().progress.samples, 4u);
    EXPECT_EQ(restarted.front().header.inputSeq, moved);
    c.reset();
    EXPECT_EQ(server->stop(), 0) << "server did not shut down cleanly";
}

TEST_F(ProgressiveGLTest, RefinementRespectsTheFlowControlWindow) {
    auto c = test::openSmallPhantom(*server);
    c->send(referenceAo(1, 4096));
    c->send(test::orbit(30.0));
    // Never acknowledged: at most max_frames_in_flight (2) frames arrive,
    // although the session would refine for thousands of passes.
    int frames = 0;
    std::uint32_t lastId = 0;
    while (auto frame = c->waitFrame(1500ms)) {
        ++frames;
        lastId = frame->header.frameId;
    }
    EXPECT_GE(frames, 1);
    EXPECT_LE(frames, 2);
    // Acknowledging (the last frame covers the earlier ones) reopens the
    // window and refinement goes on.
    c->send(p::FrameAck{0, lastId});
    std::optional<ReceivedFrame> refined;
    for (int i = 0; i < 6 && !refined; ++i) {
        auto frame = test::nextAckedFrame(*c);
        ASSERT_TRUE(frame);
        if ((frame->header.flags & p::FRAME_PROGRESSIVE) && frame->header.pass > 0) refined = frame;
    }
    EXPECT_TRUE(refined) << "refinement did not resume after the ack";
}

TEST_F(ProgressiveGLTest, LongRefinementDoesNotStarveAnotherSession) {
    auto refining = test::openSmallPhantom(*server);
    refining->send(referenceAo(1, 4096));
    const std::uint32_t refineSeq = refining->send(test::orbit(30.0));
    // Let refinement get going (pass 1 or later has arrived).
    ASSERT_FALSE(passesUntilFinal(*refining, refineSeq, 4).empty());
    auto other = test::openSmallPhantom(*server);
    const std::uint32_t seq = other->send(test::orbit(90.0));
    std::optional<ReceivedFrame> otherFinal;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    bool refiningFinished = false;
    while (!otherFinal && std::chrono::steady_clock::now() < deadline) {
        // Keep the refining client's window open so it competes all along.
        while (auto item = refining->receive(0ms)) {
            if (auto* f = std::get_if<ReceivedFrame>(&*item)) {
                refining->send(p::FrameAck{0, f->header.frameId});
                refiningFinished |= (f->header.flags & p::FRAME_FINAL) != 0;
            }
        }
        auto frame = test::nextAckedFrame(*other, 100ms);
        if (frame && frame->header.inputSeq >= seq && (frame->header.flags & p::FRAME_FINAL))
            otherFinal = frame;
    }
    ASSERT_TRUE(otherFinal) << "the second session never got its final frame";
    EXPECT_FALSE(refiningFinished) << "4096 passes cannot be done already";
}

// The idle still of a method without samples of its own (phong) is refined
// over set_quality's still_passes (StillAccumulation.h): one progressive
// frame per pass, each with its progress, the last flagged final. Pass 0 is
// the plain still, unchanged, and the last is the frame of that many
// stratified passes drawn at once (phong `passes`), up to each pass's 8-bit
// rounding and its clamp of highlights above 1 (the one-frame passes add in
// float before the clamp).
TEST_F(ProgressiveGLTest, AnIdleStillIsRefinedIntoTheFrameOfItsPasses) {
    constexpr std::uint32_t PASSES = 4;
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetQuality quality;
    quality.encoding = p::Encoding::Raw;
    quality.stillPasses = PASSES;
    c->send(quality);
    c->send(p::SetViewport{0, 96, 96});
    c->send(p::OpenDataset{0, "demo:chest-ct"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    const auto refined = passesUntilFinal(*c, c->send(test::orbit(30.0, 20.0, 400.0)));
    ASSERT_EQ(refined.size(), PASSES);
    for (std::uint32_t i = 0; i < PASSES; ++i) {
        const Pass& pass = refined[i];
        EXPECT_EQ(pass.header.pass, i);
        EXPECT_EQ(pass.progress.samples, i + 1);
        EXPECT_DOUBLE_EQ(pass.progress.fraction, (i + 1.0) / PASSES);
        EXPECT_EQ((pass.header.flags & p::FRAME_FINAL) != 0, i + 1 == PASSES);
    }
    EXPECT_EQ(refined.back().header.passCount, PASSES);

    // The same camera as one frame: first one pass, then PASSES at once.
    quality.stillPasses = 1;
    c->send(quality);
    auto stillOf = [&](int phongPasses, double azimuth) -> std::optional<ReceivedFrame> {
        p::SetMethod phong;
        phong.name = "phong";
        phong.parameters = {{"passes", phongPasses}};
        c->send(phong);
        const std::uint32_t seq = c->send(test::orbit(azimuth, 20.0, 400.0));
        for (int i = 0; i < 20; ++i) {
            auto frame = test::nextAckedFrame(*c);
            if (!frame) return std::nullopt;
            EXPECT_FALSE(frame->header.flags & p::FRAME_PROGRESSIVE) << "still_passes 1";
            if (frame->header.inputSeq >= seq && (frame->header.flags & p::FRAME_FINAL))
                return frame;
        }
        return std::nullopt;
    };
    // Another camera first, or the unchanged state would draw no frame.
    ASSERT_TRUE(stillOf(1, 60.0));
    const auto single = stillOf(1, 30.0);
    ASSERT_TRUE(stillOf(static_cast<int>(PASSES), 60.0));
    const auto atOnce = stillOf(static_cast<int>(PASSES), 30.0);
    ASSERT_TRUE(single && atOnce);
    EXPECT_TRUE(refined.front().payload == single->payload) << "pass 0 is the plain still";
    const std::vector<std::uint8_t>& mean = refined.back().payload;
    ASSERT_EQ(mean.size(), atOnce->payload.size());
    double meanToAtOnce = 0.0, meanToSingle = 0.0;
    std::size_t over2 = 0;
    for (std::size_t i = 0; i < mean.size(); ++i) {
        const int d = std::abs(mean[i] - atOnce->payload[i]);
        meanToAtOnce += d;
        over2 += d > 2 ? 1 : 0;
        meanToSingle += std::abs(mean[i] - single->payload[i]);
    }
    meanToAtOnce /= static_cast<double>(mean.size());
    meanToSingle /= static_cast<double>(mean.size());
    RecordProperty("mean_abs_codes_to_passes_at_once", std::to_string(meanToAtOnce));
    RecordProperty("mean_abs_codes_to_one_pass", std::to_string(meanToSingle));
    EXPECT_LT(meanToAtOnce, 0.25);
    EXPECT_LT(static_cast<double>(over2), 0.01 * static_cast<double>(mean.size()));
    EXPECT_GT(meanToSingle, 4.0 * meanToAtOnce) << "refinement changed the still";
}

// The frames of input `seq` and later up to a final one, interactive ones
// aside, and the task-0 progress meanwhile (a structure built in steps).
struct FramesAndProgress {
    std::vector<ReceivedFrame> frames;
    std::vector<p::Progress> progress;
};

FramesAndProgress framesUntilFinal(Client& c, std::uint32_t seq) {
    FramesAndProgress out;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline &&
           (out.frames.empty() || !(out.frames.back().header.flags & p::FRAME_FINAL))) {
        auto item = c.receive(SESSION_TIMEOUT);
        if (!item) break;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId == 0)
                out.progress.push_back(*pr);
            continue;
        }
        auto* frame = std::get_if<ReceivedFrame>(&*item);
        if (!frame) continue;
        c.send(p::FrameAck{0, frame->header.frameId});
        if (frame->header.inputSeq >= seq && !(frame->header.flags & p::FRAME_INTERACTIVE))
            out.frames.push_back(std::move(*frame));
    }
    return out;
}

// Raw frames and one still pass, `dataset` opened at size^2 with `method`,
// then an orbit: its seq (nullopt when the dataset did not open).
std::optional<std::uint32_t> orbitWith(Client& c, const std::string& dataset, int size,
                                       const p::SetMethod& method) {
    p::SetQuality quality;
    quality.encoding = p::Encoding::Raw;
    quality.stillPasses = 1;
    c.send(quality);
    c.send(p::SetViewport{0, static_cast<std::uint32_t>(size), static_cast<std::uint32_t>(size)});
    c.send(p::OpenDataset{0, dataset});
    if (!c.waitMessage("dataset_opened", SESSION_TIMEOUT)) return std::nullopt;
    c.send(method);
    return c.send(test::orbit(30.0));
}

// A fine light volume (lightvol at resolution 1 on demo:phantom:64: two
// faces of 64^3 cells, past what is built whole under a budget) is built
// over the idle session's turns, a slice budget each (docs/methods/
// lightvol.md, "Builds in steps"): the first frame shades with a coarse
// preview and is sent as refining, the passes while the build goes on send
// nothing, and the last frame, final, is drawn with the volume built (the
// orbit's interactive frame aside). Before, the first frame waited for the
// whole build on the render thread and came final at once.
TEST_F(ProgressiveGLTest, AFineLightVolumeIsBuiltOverTheSessionsTurns) {
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetMethod method;
    method.name = "lightvol";
    method.parameters = {{"resolution", 1.0}, {"levelFromImage", "off"}};
    const auto seq = orbitWith(*c, "demo:phantom:64", 64, method);
    ASSERT_TRUE(seq);
    auto [frames, progress] = framesUntilFinal(*c, *seq);
    ASSERT_FALSE(frames.empty());
    ASSERT_TRUE(frames.back().header.flags & p::FRAME_FINAL) << "no final frame";
    ASSERT_EQ(frames.size(), 2u) << "the preview, then the frame of the volume built";
    EXPECT_TRUE(frames[0].header.flags & p::FRAME_PROGRESSIVE);
    EXPECT_FALSE(frames[0].header.flags & p::FRAME_FINAL);
    EXPECT_FALSE(frames[1].header.flags & p::FRAME_PROGRESSIVE);
    EXPECT_NE(frames[0].payload, frames[1].payload) << "the preview is coarser";
    // The preview's progress is the build's: how far, not a sample count.
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.front().frameId, frames[0].header.frameId);
    EXPECT_EQ(progress.front().message, "building lighting");
    EXPECT_LT(progress.front().fraction, 1.0);
    for (std::size_t i = 1; i < progress.size(); ++i) {  // the build's, without frames
        EXPECT_FALSE(progress[i].frameId.has_value());
        EXPECT_GE(progress[i].fraction, progress[i - 1].fraction);
    }

    // A still of the same state draws with the same volume: the same pixels.
    c->send(p::RequestStill{0});
    std::optional<ReceivedFrame> still;
    for (int i = 0; i < 20 && !still; ++i) {
        auto frame = test::nextAckedFrame(*c);
        if (!frame) break;
        if (frame->header.flags & p::FRAME_FINAL) still = std::move(frame);
    }
    ASSERT_TRUE(still);
    EXPECT_EQ(still->payload, frames[1].payload);
}

// A large volume's stored gradient (demo:phantom:257, past 2^24 voxels) is
// built over the idle session's turns too (docs/methods/baselines.md,
// "Gradients built in steps"): the first frame takes the gradient on the
// fly and is sent as refining, with the build's progress, the passes while
// the build goes on send nothing, and the last frame, final, is drawn with
// the stored gradient: the same picture up to the 8-bit stored gradient's
// rounding. Before, the first frame waited for the whole build.
TEST_F(ProgressiveGLTest, ALargeVolumesGradientIsBuiltOverTheSessionsTurns) {
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetMethod method;
    method.name = "phong";
    const auto seq = orbitWith(*c, "demo:phantom:257", 48, method);
    ASSERT_TRUE(seq);
    auto [frames, progress] = framesUntilFinal(*c, *seq);
    ASSERT_FALSE(frames.empty());
    ASSERT_TRUE(frames.back().header.flags & p::FRAME_FINAL) << "no final frame";
    ASSERT_EQ(frames.size(), 2u) << "on the fly, then with the gradient built";
    EXPECT_TRUE(frames[0].header.flags & p::FRAME_PROGRESSIVE);
    EXPECT_FALSE(frames[0].header.flags & p::FRAME_FINAL);
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.front().frameId, frames[0].header.frameId);
    EXPECT_EQ(progress.front().message, "building gradients");
    EXPECT_LT(progress.front().fraction, 1.0);
    ASSERT_EQ(frames[0].payload.size(), frames[1].payload.size());
    double meanAbs = 0.0;
    int maxAbs = 0;
    for (std::size_t i = 0; i < frames[0].payload.size(); ++i) {
        const int d = std::abs(frames[0].payload[i] - frames[1].payload[i]);
        meanAbs += d;
        maxAbs = std::max(maxAbs, d);
    }
    meanAbs /= static_cast<double>(frames[0].payload.size());
    EXPECT_LE(meanAbs, 0.5);  // GradientSourceGLTest's tolerance for 8-bit data
    EXPECT_LE(maxAbs, 12);
}

// A screenshot draws the refined still's passes at once: the frame the
// refinement reaches (up to rounding and the clamp, as above), whether or
// not the refinement had finished, and so the same pixels every time. A
// one-pass screenshot was 2.3 codes from it.
TEST_F(ProgressiveGLTest, AScreenshotIsTheStillItsRefinementReaches) {
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetQuality quality;
    quality.encoding = p::Encoding::Raw;
    c->send(quality);  // still_passes: the default, 4
    c->send(p::SetViewport{0, 96, 96});
    c->send(p::OpenDataset{0, "demo:chest-ct"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    const auto refined = passesUntilFinal(*c, c->send(test::orbit(30.0, 20.0, 400.0)));
    ASSERT_EQ(refined.size(), 4u);
    const std::uint32_t seq = c->send(p::Screenshot{});
    std::optional<ReceivedFrame> shot;
    for (int i = 0; i < 20 && !shot; ++i) {
        auto frame = test::nextAckedFrame(*c);
        ASSERT_TRUE(frame);
        if (frame->header.inputSeq >= seq && (frame->header.flags & p::FRAME_SCREENSHOT))
            shot = std::move(frame);
    }
    ASSERT_TRUE(shot);
    const std::vector<std::uint8_t> pixels = test::pngPixels(shot->payload);
    const std::vector<std::uint8_t>& mean = refined.back().payload;
    ASSERT_EQ(pixels.size(), mean.size());
    double toRefined = 0.0, toFirstPass = 0.0;
    for (std::size_t i = 0; i < mean.size(); ++i) {
        toRefined += std::abs(pixels[i] - mean[i]);
        toFirstPass += std::abs(pixels[i] - refined.front().payload[i]);
    }
    toRefined /= static_cast<double>(mean.size());
    toFirstPass /= static_cast<double>(mean.size());
    RecordProperty("mean_abs_codes_to_refined", std::to_string(toRefined));
    RecordProperty("mean_abs_codes_to_first_pass", std::to_string(toFirstPass));
    EXPECT_LT(toRefined, 0.25);
    EXPECT_GT(toFirstPass, 4.0 * toRefined);
}

// Orbits `steps` times, acknowledging every frame `delay` after it came (the
// client says it held none): a link that takes that long per frame, to the
// server. Pings are answered at once, as on a real link whose round trip is
// short but whose rate is low. The seq of the last orbit.
std::uint32_t orbitOverASlowLink(Client& c, int steps, std::chrono::milliseconds delay) {
    std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint32_t>> acks;
    std::uint32_t seq = c.send(test::orbit(0.0, 20.0, 400.0));
    int sent = 1;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline && (sent < steps || !acks.empty())) {
        if (auto item = c.receive(10ms))
            if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
                acks.emplace_back(std::chrono::steady_clock::now() + delay, frame->header.frameId);
                if ((frame->header.flags & p::FRAME_INTERACTIVE) && sent < steps)
                    seq = c.send(test::orbit(3.0 * sent++, 20.0, 400.0));
            }
        while (!acks.empty() && acks.front().first <= std::chrono::steady_clock::now()) {
            c.send(p::FrameAck{0, acks.front().second});
            acks.pop_front();
        }
    }
    return seq;
}

// On a link the adaptation lowered, the refined still's middle passes are
// summed but kept back: the first pass comes at once and the converged mean
// last, two lossless frames instead of four (a 1070x859 CT still: 1.7 MB
// instead of 3.3 MB). Before, all four were sent whatever the link.
TEST_F(ProgressiveGLTest, ASlowLinkGetsTheFirstAndTheConvergedPassOfAStill) {
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetQuality quality;  // JPEG motion frames (lossy: adapted), PNG stills
    quality.stillPasses = 4;
    c->send(quality);
    c->send(p::SetViewport{0, 96, 96});
    c->send(p::OpenDataset{0, "demo:chest-ct"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    // 400 ms a frame against the 150 ms target, long enough for the
    // server's pings (about one a second) to show the round trip is short.
    const std::uint32_t seq = orbitOverASlowLink(*c, 12, 400ms);
    c->send(p::GetStats{});
    auto stats = c->waitMessage("stats", SESSION_TIMEOUT);
    ASSERT_TRUE(stats);
    auto* s = std::get_if<p::Stats>(&*stats);
    ASSERT_TRUE(s && s->session && s->session->link);
    ASSERT_GT(s->session->link->level, 0u) << "the slow link did not lower the level";
    const auto refined = passesUntilFinal(*c, seq);
    ASSERT_EQ(refined.size(), 2u) << "the middle passes were sent";
    EXPECT_EQ(refined[0].header.pass, 0u);
    EXPECT_EQ(refined[0].progress.samples, 1u);
    EXPECT_EQ(refined[1].header.pass, 1u);
    EXPECT_EQ(refined[1].header.passCount, 2u);
    EXPECT_EQ(refined[1].progress.samples, 4u) << "the mean of all four passes";
    EXPECT_TRUE(refined[1].header.flags & p::FRAME_FINAL);
}

}  // namespace
}  // namespace obscura
