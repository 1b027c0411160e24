// Version negotiation and the per-session guards (seq order, input rate).
#include <gtest/gtest.h>

#include "obscura/protocol/Handshake.h"
#include "obscura/protocol/RateLimiter.h"
#include "obscura/protocol/SequenceChecker.h"

namespace obscura::protocol {
namespace {

TEST(Handshake, PicksHighestCommonVersion) {
    EXPECT_EQ(*negotiateVersion(Hello{1, 5, 1, ""}, 1, 3), 3u);
    EXPECT_EQ(*negotiateVersion(Hello{1, 2, 1, ""}, 1, 3), 2u);
    EXPECT_EQ(*negotiateVersion(Hello{1, 9, 3, ""}, 1, 3), 3u);
}

TEST(Handshake, RejectsDisjointVersions) {
    auto tooNew = negotiateVersion(Hello{4, 9, 5, ""}, 1, 3);
    ASSERT_FALSE(tooNew);
    EXPECT_EQ(tooNew.error().code, ErrorCode::UnsupportedVersion);
    EXPECT_EQ(tooNew.error().field, "protocol_version");
    EXPECT_EQ(tooNew.error().seq, 4u);
    EXPECT_FALSE(negotiateVersion(Hello{1, 1, 1, ""}, 2, 3));
}

TEST(Handshake, WelcomeAnswersHello) {
    auto welcome = makeWelcome(Hello{7, PROTOCOL_VERSION, MIN_PROTOCOL_VERSION, "cli"},
                               Capabilities{}, "session-1", "obscura-test", true);
    ASSERT_TRUE(welcome);
    EXPECT_EQ(welcome->seq, 7u);
    EXPECT_EQ(welcome->protocolVersion, static_cast<std::uint32_t>(PROTOCOL_VERSION));
    EXPECT_EQ(welcome->sessionId, "session-1");
    EXPECT_TRUE(welcome->authRequired);
    EXPECT_FALSE(makeWelcome(Hello{7, 99, 99, ""}, Capabilities{}, "s"));
}

TEST(Handshake, ClientChecksWelcomeVersion) {
    const Hello hello{1, 3, 2, ""};
    Welcome welcome;
    welcome.protocolVersion = 2;
    EXPECT_TRUE(checkWelcome(hello, welcome));
    welcome.protocolVersion = 4;
    auto r = checkWelcome(hello, welcome);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::UnsupportedVersion);
}

TEST(SequenceChecker, RequiresStrictlyIncreasingSeq) {
    SequenceChecker checker;
    EXPECT_TRUE(checker.accept(5));
    EXPECT_TRUE(checker.accept(6));
    EXPECT_TRUE(checker.accept(100));
    auto same = checker.accept(100);
    ASSERT_FALSE(same);
    EXPECT_EQ(same.error().code, ErrorCode::BadValue);
    EXPECT_EQ(same.error().field, "seq");
    EXPECT_FALSE(checker.accept(3));
    EXPECT_EQ(checker.last(), 100u);
    EXPECT_TRUE(checker.accept(101));
}

TEST(RateLimiter, AllowsBurstThenLimits) {
    RateLimiter limiter(10.0, 3.0);
    EXPECT_TRUE(limiter.accept(0));
    EXPECT_TRUE(limiter.accept(0));
    EXPECT_TRUE(limiter.accept(0));
    auto r = limiter.accept(0);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::RateLimited);
    EXPECT_FALSE(limiter.accept(50'000));  // half a token
    EXPECT_TRUE(limiter.accept(100'000));  // one token after 0.1 s at 10/s
    EXPECT_FALSE(limiter.accept(100'000));
}

TEST(RateLimiter, RefillsUpToBurstOnly) {
    RateLimiter limiter(Limits{});
    EXPECT_TRUE(limiter.accept(0));
    int accepted = 0;
    while (limiter.accept(60'000'000)) ++accepted;  // after a minute idle
    EXPECT_EQ(accepted, static_cast<int>(Limits{}.maxInputBurst));
}

TEST(RateLimiter, ToleratesClockGoingBackwards) {
    RateLimiter limiter(1.0, 1.0);
    EXPECT_TRUE(limiter.accept(10'000'000));
    EXPECT_FALSE(limiter.accept(5'000'000));
    EXPECT_TRUE(limiter.accept(11'000'000));
}

}  // namespace
}  // namespace obscura::protocol
