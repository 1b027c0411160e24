// The link estimate against a real obscura-server on loopback (docs/
// streaming.md "Adaptation"): get_stats carries stats.session.link once
// frames were acked, with the ping's round trip, a delivery rate, the
// configured target, and level 0 (the client's own quality) on loopback.
// The shaped links themselves are tests/net/shaped_link_test.sh.
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
namespace p = protocol;
using test::SESSION_TIMEOUT;

class LinkStatsGLTest : public test::ServerFixture {};

std::optional<p::Stats> statsOf(client::Client& c) {
    const std::uint32_t seq = c.send(p::GetStats{});
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto message = c.waitMessage("stats", SESSION_TIMEOUT);
        if (!message) return std::nullopt;
        if (const auto* stats = std::get_if<p::Stats>(&*message); stats && stats->seq == seq)
            return *stats;
    }
    return std::nullopt;
}

TEST_F(LinkStatsGLTest, GetStatsReportsTheLinkEstimateAndTheChoice) {
    auto c = test::openSmallPhantom(*server);
    for (int i = 0; i < 8; ++i) {
        const std::uint32_t seq = c->send(test::orbit(7.0 * i));
        while (true) {
            auto frame = test::nextAckedFrame(*c);
            ASSERT_TRUE(frame) << "step " << i;
            if (frame->header.inputSeq >= seq) break;
        }
    }
    // The server pings about once a second; a pong must have come back.
    std::this_thread::sleep_for(1500ms);
    auto stats = statsOf(*c);
    ASSERT_TRUE(stats);
    ASSERT_TRUE(stats->session);
    ASSERT_TRUE(stats->session->link) << "no stats.session.link";
    const p::LinkStats& link = *stats->session->link;
    EXPECT_GT(link.rttMs, 0.0);
    EXPECT_LT(link.rttMinMs, 200.0) << "loopback";
    EXPECT_GT(link.deliveryKbps, 0.0);
    EXPECT_EQ(link.targetLatencyMs, 150.0) << "the default target_latency_ms";
    EXPECT_EQ(link.level, 0u) << "loopback is never the bottleneck";
    EXPECT_EQ(link.scaleFactor, 1.0);
    EXPECT_EQ(link.changes, 0u);
}

// A client as busy as a shared workstation: it holds each frame 150 ms
// (decode and display under load) before acking, and says so in held_ms.
// On loopback that time is the client's, not the link's: the server's link
// delay stays small and nothing is lowered, where the bare ack delay (the
// old estimate) would be over the 150 ms target with nearly all of it
// "transit" and the level would drop.
TEST_F(LinkStatsGLTest, ABusyClientsHeldTimeIsNotTakenForTheLink) {
    auto c = test::openSmallPhantom(*server);
    constexpr auto HOLD = 150ms;
    for (int i = 0; i < 12; ++i) {
        const std::uint32_t seq = c->send(test::orbit(5.0 * i));
        while (true) {
            auto frame = c->waitFrame(SESSION_TIMEOUT);
            ASSERT_TRUE(frame) << "step " << i;
            std::this_thread::sleep_for(HOLD);
            c->send(client::ackOf(*frame));
            if (frame->header.inputSeq >= seq) break;
        }
    }
    auto stats = statsOf(*c);
    ASSERT_TRUE(stats && stats->session && stats->session->link);
    const p::LinkStats& link = *stats->session->link;
    EXPECT_GE(link.clientHeldMs, 140.0);
    EXPECT_LT(link.rttMs, 75.0) << "the held time was counted as the link's";
    EXPECT_EQ(link.level, 0u);
    EXPECT_EQ(link.changes, 0u);
    EXPECT_GE(link.latencyEstimateMs, 140.0) << "the user still waits for the client";
}

}  // namespace
}  // namespace obscura
