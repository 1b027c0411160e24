// The link estimator and the adaptation it drives, on synthetic timelines:
// a link is a rate and a round trip, and each frame's ack comes back when
// a frame of that size would have crossed it.
#include <gtest/gtest.h>

#include <cstdio>

#include "obscura/session/LinkAdaptation.h"
#include "obscura/session/LinkEstimator.h"

namespace obscura {
namespace {

using Clock = LinkEstimator::Clock;
using namespace std::chrono_literals;

struct SimulatedLink {
    double bitsPerSecond;
    Clock::duration rtt;
    // Frames cross one after another: a frame waits for the one before.
    Clock::time_point linkFreeAt{};

    Clock::time_point ackAt(Clock::time_point sent, std::size_t bytes) {
        const auto start = std::max(sent, linkFreeAt);
        const auto transit = std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(static_cast<double>(bytes) * 8.0 / bitsPerSecond));
        linkFreeAt = start + transit;
        return linkFreeAt + rtt;
    }
};

TEST(LinkEstimatorTest, BackToBackFramesMeasureTheLinkRateAndItsRoundTrip) {
    LinkEstimator estimator;
    SimulatedLink link{10e6, 40ms};
    Clock::time_point t{};
    // Two frames in flight at a time (the scheduler's window), 100 KB each:
    // the link is the bottleneck, as when a user drags on a slow link.
    std::uint32_t id = 1;
    std::vector<std::pair<std::uint32_t, Clock::time_point>> acks;
    for (int i = 0; i < 40; ++i, ++id) {
        if (acks.size() >= 2) {
            t = std::max(t, acks.front().second);
            estimator.onAck(acks.front().first, acks.front().second);
            acks.erase(acks.begin());
        }
        estimator.onSent(id, 100'000, t, 20ms, true);
        acks.push_back({id, link.ackAt(t, 100'000)});
    }
    const auto e = estimator.estimates();
    EXPECT_NEAR(e.deliveryBitsPerSecond, 10e6, 1e6);
    // The smallest ack delay is a whole frame's transit (80 ms) plus the trip.
    EXPECT_NEAR(e.rttMinMs, 120.0, 5.0);
    EXPECT_GT(e.samples, 30u);
}

// Two frames in flight, and every fifth ack held back 150 ms by a client
// that does not say so (held_ms 0): the frame behind it crossed the link
// during the stall and is acked at once after it. The frame sent on the
// late ack then counts two frames' bytes in the span of one; the sends'
// span (BBR's send_elapsed) keeps the estimate at the link's rate. The
// old estimator read 13.3 Mbit/s here.
TEST(LinkEstimatorTest, AStalledClientsLateAckDoesNotInflateTheRate) {
    LinkEstimator estimator;
    SimulatedLink link{10e6, 40ms};
    Clock::time_point t{};
    std::vector<std::pair<std::uint32_t, Clock::time_point>> acks;
    Clock::time_point lastAck{};
    double highest = 0.0;
    for (std::uint32_t id = 1; id <= 60; ++id) {
        if (acks.size() >= 2) {
            auto [acked, at] = acks.front();
            acks.erase(acks.begin());
            if (acked % 5 == 0) at += 150ms;
            at = std::max(at, lastAck);  // acks leave the client in order
            lastAck = at;
            t = std::max(t, at);
            estimator.onAck(acked, at);
            highest = std::max(highest, estimator.estimates().deliveryBitsPerSecond);
        }
        estimator.onSent(id, 100'000, t, 20ms, true);
        acks.push_back({id, link.ackAt(t, 100'000)});
    }
    std::printf("highest estimate: %.2f Mbit/s on the 10 Mbit/s link\n", highest / 1e6);
    EXPECT_GT(highest, 8e6);
    EXPECT_LT(highest, 11e6);
}

TEST(LinkEstimatorTest, AcksAreCumulativeAndUnknownFramesAreIgnored) {
    LinkEstimator estimator;
    Clock::time_point t{};
    estimator.onSent(1, 1000, t, 0ms, true);
    estimator.onSent(2, 1000, t + 1ms, 0ms, false);
    EXPECT_FALSE(estimator.onAck(0, t).has_value());  // older than any frame sent
    const auto sample = estimator.onAck(2, t + 11ms);
    ASSERT_TRUE(sample.has_value());
    EXPECT_FALSE(sample->interactive);  // the newest frame the ack covers
    EXPECT_EQ(sample->ackDelay, 10ms);
    EXPECT_FALSE(estimator.onAck(2, t + 12ms).has_value());  // nothing left to cover
    EXPECT_EQ(estimator.estimates().samples, 1u);
}

TEST(LinkEstimatorTest, RemembersABoundedNumberOfUnackedFrames) {
    LinkEstimator estimator;
    Clock::time_point t{};
    for (std::uint32_t id = 1; id <= 1000; ++id) estimator.onSent(id, 10, t, 0ms, true);
    // The oldest were forgotten; an ack for them covers nothing.
    EXPECT_FALSE(estimator.onAck(10, t + 1ms).has_value());
    EXPECT_TRUE(estimator.onAck(1000, t + 1ms).has_value());
}

// A closed loop: each input waits for the previous frame, as the stream
// bench does. Frame bytes follow the adaptation's level.
struct Loop {
    LinkEstimator estimator;
    LinkAdaptation adaptation;
    SimulatedLink link;
    Clock::time_point t{};
    std::uint32_t id = 1;
    double lastLatencyMs = 0.0;
    // The client's own time between a frame's arrival and its ack (decode,
    // display), and whether its frame_ack says so (held_ms).
    Clock::duration clientHold = 0ms;
    bool reportsHold = true;

    Loop(double targetMs, double bitsPerSecond, Clock::duration rtt)
        : adaptation(targetMs), link{bitsPerSecond, rtt} {}

    std::size_t bytesAt(const LinkChoice& c) const {
        // 200 KB at level 0; JPEG bytes fall about 0.7x a level.
        const double quality = c.jpegQualityCap >= 100 ? 1.0 : c.jpegQualityCap / 100.0;
        return static_cast<std::size_t>(200'000.0 * quality * c.scaleFactor * c.scaleFactor);
    }

    void step(Clock::duration server = 20ms) {
        // The connection's ping, on the idle link between frames.
        estimator.onRoundTrip(link.rtt, t);
        const auto input = t;
        const auto sent = input + server;
        const std::size_t bytes = bytesAt(adaptation.choice());
        estimator.onSent(id, bytes, sent, server, true);
        const auto ack = link.ackAt(sent, bytes) + clientHold;
        auto sample = estimator.onAck(id++, ack, reportsHold ? clientHold : 0ms);
        adaptation.update(*sample, estimator.estimates(), ack);
        // What the user saw: input to the frame shown (the ack's trip back is not theirs).
        lastLatencyMs =
            std::chrono::duration<double, std::milli>(ack - link.rtt / 2 - input).count();
        t = ack;
    }
};

TEST(LinkEstimatorTest, OneFrameAtATimeMeasuresTheRateFromTransitsOverThePingsRoundTrip) {
    Loop loop(0.0, 10e6, 40ms);
    for (int i = 0; i < 20; ++i) loop.step();
    const auto e = loop.estimator.estimates();
    EXPECT_NEAR(e.rttMinMs, 40.0, 1.0);
    EXPECT_NEAR(e.deliveryBitsPerSecond, 10e6, 0.5e6);
    EXPECT_NEAR(e.rttSmoothedMs, 200.0, 5.0);  // 160 ms of transit and the trip
}

TEST(LinkAdaptationTest, ASlowLinkLowersTheLevelUntilTheLatencyMeetsTheTarget) {
    Loop loop(150.0, 10e6, 40ms);  // 200 KB takes 160 ms on 10 Mbit/s
    loop.step();
    EXPECT_GT(loop.lastLatencyMs, 150.0);
    for (int i = 0; i < 60; ++i) loop.step();
    EXPECT_GT(loop.adaptation.choice().level, 0);
    EXPECT_LT(loop.lastLatencyMs, 150.0);
    EXPECT_LT(loop.adaptation.choice().jpegQualityCap, 100);
}

TEST(LinkAdaptationTest, AFastLinkKeepsTheClientsQuality) {
    Loop loop(150.0, 1e9, 1ms);
    for (int i = 0; i < 60; ++i) loop.step();
    EXPECT_EQ(loop.adaptation.choice(), LinkAdaptation::level(0));
    EXPECT_EQ(loop.adaptation.changes(), 0u);
}

TEST(LinkAdaptationTest, ASlowRenderIsNoReasonToSendFewerBytes) {
    // 400 ms on the server, fast link: the latency is over the target, but
    // fewer bytes would not shorten it.
    Loop loop(150.0, 1e9, 1ms);
    for (int i = 0; i < 30; ++i) loop.step(400ms);
    EXPECT_EQ(loop.adaptation.choice().level, 0);
}

TEST(LinkAdaptationTest, ComesBackUpWhenTheLinkRecovers) {
    Loop loop(150.0, 5e6, 40ms);
    for (int i = 0; i < 60; ++i) loop.step();
    const int low = loop.adaptation.choice().level;
    ASSERT_GT(low, 0);
    loop.link.bitsPerSecond = 1e9;
    for (int i = 0; i < 400; ++i) loop.step();
    EXPECT_EQ(loop.adaptation.choice().level, 0);
}

TEST(LinkAdaptationTest, DoesNotOscillateOnASteadyLink) {
    Loop loop(150.0, 10e6, 40ms);
    for (int i = 0; i < 40; ++i) loop.step();
    const auto settled = loop.adaptation.changes();
    for (int i = 0; i < 200; ++i) loop.step();
    // At most one probe up and back down per few seconds of frames.
    EXPECT_LE(loop.adaptation.changes() - settled, 8u);
}

TEST(LinkAdaptationTest, ABusyClientThatSaysSoIsNotTakenForASlowLink) {
    // A fast link, and a client that takes 200 ms to decode and show each
    // frame (its CPU shared with other work). Fewer bytes would not make it
    // faster; without held_ms its ack delays look like a slow link.
    Loop silent(150.0, 1e9, 1ms);
    silent.clientHold = 200ms;
    silent.reportsHold = false;
    for (int i = 0; i < 30; ++i) silent.step();
    EXPECT_GT(silent.adaptation.choice().level, 0) << "the failure held_ms is for";

    Loop busy(150.0, 1e9, 1ms);
    busy.clientHold = 200ms;
    for (int i = 0; i < 30; ++i) busy.step();
    EXPECT_EQ(busy.adaptation.choice().level, 0);
    EXPECT_EQ(busy.adaptation.changes(), 0u);
    const auto e = busy.estimator.estimates();
    EXPECT_NEAR(e.rttSmoothedMs, 2.6, 0.5) << "the link's own: 1.6 ms of transit and the trip";
    EXPECT_NEAR(e.clientHeldMs, 200.0, 1.0);
    // The user still waits for the client: the estimate counts it.
    EXPECT_NEAR(busy.adaptation.latencyEstimateMs(), 220.0, 5.0);
}

TEST(LinkAdaptationTest, ASlowLinkStillLowersTheLevelOfABusyClient) {
    Loop loop(150.0, 10e6, 40ms);
    loop.clientHold = 30ms;
    for (int i = 0; i < 60; ++i) loop.step();
    EXPECT_GT(loop.adaptation.choice().level, 0);
    EXPECT_NEAR(loop.estimator.estimates().deliveryBitsPerSecond, 10e6, 1.5e6);
}

TEST(LinkEstimatorTest, AHeldTimeIsCappedByTheAckDelay) {
    // A client may not claim it held a frame longer than the ack took: the
    // link's delay never goes below zero.
    LinkEstimator estimator;
    Clock::time_point t{};
    estimator.onSent(1, 1000, t, 0ms, true);
    const auto sample = estimator.onAck(1, t + 10ms, 60s);
    ASSERT_TRUE(sample.has_value());
    EXPECT_EQ(sample->ackDelay, 0ms);
    EXPECT_EQ(sample->clientHeld, 10ms);
    EXPECT_GE(estimator.estimates().rttMinMs, 0.0);
}

TEST(LinkAdaptationTest, OffMeansLevelZero) {
    Loop loop(0.0, 1e6, 80ms);
    for (int i = 0; i < 30; ++i) loop.step();
    EXPECT_EQ(loop.adaptation.choice().level, 0);
}

}  // namespace
}  // namespace obscura
