// The render scheduler's rules (FrameScheduler.h), on simulated time: no GL,
// no sockets, no threads.
#include <gtest/gtest.h>

#include <map>

#include "obscura/session/FrameScheduler.h"

namespace obscura {
namespace {

using Clock = FrameScheduler::Clock;
using std::chrono::milliseconds;

constexpr WorkResult PLAIN{true, false, false};
constexpr WorkResult REFINING{true, true, false};
constexpr WorkResult CONVERGED{true, true, true};
constexpr WorkResult SLICE{true, false, false, true};  // one slice of a longer frame

// Takes the next item, renders it for `cost` (advancing `now`) and reports it.
std::optional<WorkItem> runOne(FrameScheduler& s, Clock::time_point& now,
                               const std::map<std::uint64_t, milliseconds>& cost,
                               WorkResult result = PLAIN) {
    auto choice = s.next(now);
    if (!choice.work) return std::nullopt;
    const milliseconds c =
        cost.count(choice.work->session) ? cost.at(choice.work->session) : milliseconds(1);
    now += c;
    s.finished(*choice.work, c, result, now);
    return choice.work;
}

TEST(FrameSchedulerTest, NothingWithoutState) {
    FrameScheduler s;
    s.addSession(1);
    const auto choice = s.next(Clock::now());
    EXPECT_FALSE(choice.work);
    EXPECT_FALSE(choice.wakeAt);
}

TEST(FrameSchedulerTest, InteractiveThenFinalAfterIdle) {
    FrameScheduler s({milliseconds(150), 2});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 7, now);
    auto item = runOne(s, now, {{1, milliseconds(5)}});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    EXPECT_EQ(item->seq, 7u);
    // Quiet, but not yet for `idle` since the interactive frame ended.
    auto choice = s.next(now);
    EXPECT_FALSE(choice.work);
    ASSERT_TRUE(choice.wakeAt);
    EXPECT_EQ(*choice.wakeAt, now + milliseconds(150));
    now = *choice.wakeAt;
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_FALSE(s.next(now).work);  // a plain method: nothing more
}

TEST(FrameSchedulerTest, InteractiveOfAnySessionBeforeOthersRefinement) {
    FrameScheduler s({milliseconds(0), 2});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {}, PLAIN);                                       // 1 interactive
    ASSERT_EQ(runOne(s, now, {}, REFINING)->kind, WorkKind::Final);  // 1 final, pass 0
    s.acknowledge(1, 100);
    // Session 1 has used far less time than 2, but 2's input comes first.
    s.update(2, 1, now);
    runOne(s, now, {{2, milliseconds(500)}});
    s.acknowledge(2, 100);
    s.update(2, 2, now);
    const auto item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
}

TEST(FrameSchedulerTest, StillsWaitForInteractiveFrames) {
    FrameScheduler s({milliseconds(0), 4});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});
    runOne(s, now, {});  // final
    EXPECT_TRUE(s.requestStill(1, 5, true));
    EXPECT_FALSE(s.requestStill(1, 6, false));  // one waiting at a time
    s.update(2, 1, now);
    auto item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    item = runOne(s, now, {});  // 2's final, then 1's still: final before still
    EXPECT_EQ(item->kind, WorkKind::Final);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    EXPECT_EQ(item->kind, WorkKind::Still);
    EXPECT_TRUE(item->screenshot);
    EXPECT_EQ(item->seq, 5u);
    EXPECT_FALSE(s.next(now).work);  // a still is drawn once
}

// Two sessions that always want a frame: one costs 10× the other. Each gets
// about the same render time, so the cheap one gets about 10× the frames.
TEST(FrameSchedulerTest, RenderTimeIsSharedFairly) {
    FrameScheduler s({milliseconds(0), 1000000});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    const std::map<std::uint64_t, milliseconds> cost{{1, milliseconds(100)}, {2, milliseconds(10)}};
    std::map<std::uint64_t, int> frames;
    s.update(1, 1, now);
    s.update(2, 1, now);
    for (int i = 0; i < 440; ++i) {
        auto item = runOne(s, now, cost);
        ASSERT_TRUE(item);
        ++frames[item->session];
        s.update(item->session, item->seq + 1, now);  // wants the next frame at once
    }
    const double time1 = frames[1] * 0.1;
    const double time2 = frames[2] * 0.01;
    EXPECT_NEAR(time1 / (time1 + time2), 0.5, 0.05) << frames[1] << " vs " << frames[2];
    EXPECT_NEAR(s.usedSeconds(1), time1, 1e-6);
}

// A session that was idle starts from the busy sessions' charge: it does not
// get the whole GPU until it has caught up with their history.
TEST(FrameSchedulerTest, WakingSessionGetsNoOldCredit) {
    FrameScheduler s({milliseconds(0), 1000000});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    for (int i = 0; i < 100; ++i) {  // 10 s alone
        auto item = runOne(s, now, {{1, milliseconds(100)}});
        s.update(1, item->seq + 1, now);
    }
    s.update(2, 1, now);
    int ones = 0;
    for (int i = 0; i < 10; ++i) {
        auto item = runOne(s, now, {{1, milliseconds(100)}, {2, milliseconds(100)}});
        ASSERT_TRUE(item);
        if (item->session == 1) ++ones;
        s.update(item->session, item->seq + 1, now);
    }
    EXPECT_GE(ones, 4);
    EXPECT_LE(ones, 6);
}

// A session that rendered alone for a long time and went idle does not owe
// that time to the sessions that came meanwhile: its next input goes first.
TEST(FrameSchedulerTest, IdleSessionCarriesNoDebt) {
    FrameScheduler s({milliseconds(1000000), 1000000});
    s.addSession(1);
    s.addSession(2);
    s.addSession(3);
    auto now = Clock::now();
    s.update(1, 1, now);
    for (int i = 0; i < 100; ++i) {  // 10 s alone, then idle
        auto item = runOne(s, now, {{1, milliseconds(100)}});
        if (i < 99) s.update(1, item->seq + 1, now);
    }
    s.update(2, 1, now);
    s.update(3, 1, now);
    for (int i = 0; i < 20; ++i) {
        auto item = runOne(s, now, {{2, milliseconds(100)}, {3, milliseconds(100)}});
        ASSERT_TRUE(item);
        ASSERT_NE(item->session, 1u);
        s.update(item->session, item->seq + 1, now);
    }
    s.update(1, 200, now);
    const auto item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
}

TEST(FrameSchedulerTest, FullWindowBlocksUntilAcknowledged) {
    FrameScheduler s({milliseconds(0), 2});
    s.addSession(1);
    auto now = Clock::now();
    ASSERT_EQ(s.reserveFrame(1), 1u);
    ASSERT_EQ(s.reserveFrame(1), 2u);
    EXPECT_FALSE(s.reserveFrame(1));
    EXPECT_FALSE(s.windowOpen(1));
    s.update(1, 1, now);
    EXPECT_FALSE(s.next(now).work);
    s.update(1, 2, now);
    EXPECT_FALSE(s.next(now).work);
    EXPECT_EQ(s.framesBlocked(), 2u);  // once per version
    EXPECT_FALSE(s.next(now).work);
    EXPECT_EQ(s.framesBlocked(), 2u);
    s.acknowledge(1, 1);
    EXPECT_EQ(s.framesInFlight(1), 1u);
    const auto item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->seq, 2u);  // the newest state only
}

TEST(FrameSchedulerTest, ReleaseFreesOneFrameAckFreesAllUpToIt) {
    FrameScheduler s({milliseconds(0), 8});
    s.addSession(1);
    for (int i = 0; i < 5; ++i) s.reserveFrame(1);
    s.release(1, 3);
    EXPECT_EQ(s.framesInFlight(1), 4u);
    s.acknowledge(1, 4);
    EXPECT_EQ(s.framesInFlight(1), 1u);
    s.acknowledge(1, 99);
    EXPECT_EQ(s.framesInFlight(1), 0u);
}

TEST(FrameSchedulerTest, RefinementPassesUntilConvergedAndInputRestarts) {
    FrameScheduler s({milliseconds(0), 1000});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});
    auto item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_EQ(item->pass, 0);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Refinement);
    EXPECT_EQ(item->pass, 1);
    item = runOne(s, now, {}, CONVERGED);
    EXPECT_EQ(item->pass, 2);
    EXPECT_FALSE(s.next(now).work);
    // New input while refining: an interactive frame, then pass 0 again.
    s.redrawFinal(1);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Final);
    s.update(1, 2, now);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_EQ(item->pass, 0);
}

// Background work done (redrawFinal): the final frame drawn again is a new
// image, so its refinement begins at pass 0, whether the last one had
// converged or was still refining. A stale pass went on from the old
// passes: a refined still (StillAccumulation) summed one pass and stopped.
TEST(FrameSchedulerTest, ARedrawnFinalFrameRefinesFromPassZero) {
    FrameScheduler s({milliseconds(0), 1000});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});
    runOne(s, now, {}, REFINING);               // final, pass 0
    auto item = runOne(s, now, {}, CONVERGED);  // refinement, pass 1
    ASSERT_EQ(item->pass, 1);
    s.redrawFinal(1);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_EQ(item->pass, 0);
    item = runOne(s, now, {}, REFINING);  // refining, then redrawn
    EXPECT_EQ(item->pass, 1);
    s.redrawFinal(1);
    item = runOne(s, now, {}, REFINING);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_EQ(item->pass, 0);
    item = runOne(s, now, {}, CONVERGED);
    EXPECT_EQ(item->kind, WorkKind::Refinement);
    EXPECT_EQ(item->pass, 1);
}

// An item in flight when new input arrives does not continue refining the
// old version.
TEST(FrameSchedulerTest, StaleRefinementResultIsIgnored) {
    FrameScheduler s({milliseconds(0), 1000});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});
    auto item = s.next(now).work;
    ASSERT_EQ(item->kind, WorkKind::Final);
    s.update(1, 2, now);
    s.finished(*item, milliseconds(1), REFINING, now);
    item = runOne(s, now, {}, PLAIN);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    item = runOne(s, now, {}, PLAIN);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_FALSE(s.next(now).work);
}

TEST(FrameSchedulerTest, RemovedSessionIsNeverChosen) {
    FrameScheduler s;
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    s.removeSession(1);
    EXPECT_FALSE(s.next(now).work);
    EXPECT_FALSE(s.reserveFrame(1));
    s.update(1, 2, now);  // ignored
    EXPECT_FALSE(s.hasSession(1));
}

// Admission: a heavy session that shares the thread has its interactive
// scale lowered; alone, or once its frames are cheap, it comes back to 1.
TEST(FrameSchedulerTest, HeavyInteractiveFramesLowerTheirScaleWhileOthersWait) {
    SchedulerOptions options;
    options.idle = std::chrono::hours(1);  // no final frames in this test
    options.maxFramesInFlight = 1000;
    options.interactiveBudget = milliseconds(50);
    options.minInteractiveScale = 0.25;
    FrameScheduler s(options);
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    const std::map<std::uint64_t, milliseconds> cost{{1, milliseconds(400)}, {2, milliseconds(5)}};
    s.update(1, 1, now);
    s.update(2, 1, now);
    int heavyFrames = 0;
    for (int i = 0; i < 10000 && heavyFrames < 10; ++i) {
        auto item = runOne(s, now, cost);
        ASSERT_TRUE(item);
        if (item->session == 1) ++heavyFrames;
        s.update(item->session, item->seq + 1, now);
    }
    ASSERT_EQ(heavyFrames, 10);
    EXPECT_DOUBLE_EQ(s.interactiveScale(1), 0.25);  // the floor, not below
    EXPECT_DOUBLE_EQ(s.interactiveScale(2), 1.0);   // cheap frames keep theirs
    // Session 2 stops sending: session 1, alone, gets its scale back.
    heavyFrames = 0;
    for (int i = 0; i < 100 && heavyFrames < 20; ++i) {
        auto item = runOne(s, now, cost);
        ASSERT_TRUE(item);
        if (item->session != 1) continue;
        ++heavyFrames;
        s.update(1, item->seq + 1, now);
    }
    EXPECT_DOUBLE_EQ(s.interactiveScale(1), 1.0);
    // The factor travels with the work item.
    const auto item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_DOUBLE_EQ(item->scale, 1.0);
}

// A light client asks only while the heavy frame is being drawn (its input
// arrives, it is served, it waits for its frame): the heavy session never
// sees it waiting at a choice, yet its frames made it wait.
TEST(FrameSchedulerTest, IntermittentDemandCountsAsContention) {
    SchedulerOptions options;
    options.idle = std::chrono::hours(1);
    options.maxFramesInFlight = 1000;
    options.interactiveBudget = milliseconds(50);
    FrameScheduler s(options);
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    for (int i = 0; i < 10; ++i) {
        auto heavy = s.next(now).work;
        ASSERT_TRUE(heavy);
        ASSERT_EQ(heavy->session, 1u);
        now += milliseconds(200);
        s.update(2, static_cast<std::uint32_t>(i + 1), now);  // arrives mid-frame
        now += milliseconds(200);
        s.finished(*heavy, milliseconds(400), PLAIN, now);
        s.update(1, heavy->seq + 1, now);
        auto light = s.next(now).work;
        ASSERT_TRUE(light);
        EXPECT_EQ(light->session, 2u);  // the light input goes first
        now += milliseconds(5);
        s.finished(*light, milliseconds(5), PLAIN, now);
    }
    EXPECT_DOUBLE_EQ(s.interactiveScale(1), 0.25);
    EXPECT_DOUBLE_EQ(s.interactiveScale(2), 1.0);
}

// Two sessions of equal cost over the budget: neither is the heavy one, both
// keep their scale.
TEST(FrameSchedulerTest, EqualSessionsKeepTheirScale) {
    FrameScheduler s({std::chrono::hours(1), 1000, milliseconds(50)});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    s.update(2, 1, now);
    for (int i = 0; i < 40; ++i) {
        auto item = runOne(s, now, {{1, milliseconds(100)}, {2, milliseconds(100)}});
        ASSERT_TRUE(item);
        s.update(item->session, item->seq + 1, now);
    }
    EXPECT_DOUBLE_EQ(s.interactiveScale(1), 1.0);
    EXPECT_DOUBLE_EQ(s.interactiveScale(2), 1.0);
}

// Slices: a still drawn in slices lets another session's interactive frame
// in between, goes on where it stopped, and counts as one frame.
TEST(FrameSchedulerTest, StillInSlicesLetsOthersInteractiveFramesBetween) {
    FrameScheduler s({milliseconds(0), 4});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});  // 1 interactive
    runOne(s, now, {});  // 1 final
    ASSERT_TRUE(s.requestStill(1, 3, false));
    auto item = runOne(s, now, {{1, milliseconds(40)}}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Still);
    EXPECT_EQ(item->slice, 0u);
    // Session 2's input arrives while the still is in slices: its frame
    // goes first, then the still's next slice (not a new still).
    s.update(2, 9, now);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    item = s.next(now).work;  // 2's final (idle 0) beats the still's slice
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u);
    EXPECT_EQ(item->kind, WorkKind::Final);
    s.finished(*item, milliseconds(1), PLAIN, now);
    item = runOne(s, now, {{1, milliseconds(40)}}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    EXPECT_EQ(item->kind, WorkKind::Still);
    EXPECT_EQ(item->slice, 1u);
    EXPECT_EQ(item->seq, 3u);
    item = runOne(s, now, {{1, milliseconds(40)}}, PLAIN);  // the last slice
    ASSERT_TRUE(item);
    EXPECT_EQ(item->slice, 2u);
    EXPECT_FALSE(s.next(now).work);              // one still, drawn once
    EXPECT_NEAR(s.usedSeconds(1), 0.122, 1e-9);  // every slice is charged
}

// A final frame in slices whose state new input replaced is dropped; the
// new input's interactive frame comes instead.
TEST(FrameSchedulerTest, NewInputDropsFinalFrameInSlices) {
    FrameScheduler s({milliseconds(0), 4});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});
    auto item = runOne(s, now, {}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Final);
    s.update(1, 2, now);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    EXPECT_EQ(item->seq, 2u);
    EXPECT_EQ(item->slice, 0u);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Final);
    EXPECT_EQ(item->seq, 2u);
    EXPECT_EQ(item->slice, 0u);  // begun afresh, not the old one's next slice
}

// An interactive frame in slices is finished even when new input arrives
// meanwhile: a user who never stops moving still sees frames.
TEST(FrameSchedulerTest, InteractiveFrameInSlicesIsFinishedDespiteNewInput) {
    FrameScheduler s({milliseconds(0), 4});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    auto item = runOne(s, now, {}, SLICE);
    ASSERT_TRUE(item);
    s.update(1, 2, now);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    EXPECT_EQ(item->seq, 1u);
    EXPECT_EQ(item->slice, 1u);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->seq, 2u);
    EXPECT_EQ(item->slice, 0u);
}

// Admission sees a sliced interactive frame's whole cost, not its slices'.
TEST(FrameSchedulerTest, SlicedInteractiveFrameCountsWholeForAdmission) {
    FrameScheduler s({milliseconds(1000), 8, milliseconds(50)});
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    for (int round = 0; round < 3; ++round) {
        s.update(1, static_cast<std::uint32_t>(round + 1), now);
        s.update(2, static_cast<std::uint32_t>(round + 1), now);
        // Session 1's frames take four 40 ms slices (160 ms), 2's take 5 ms.
        for (int slice = 0; slice < 5; ++slice) {
            auto choice = s.next(now);
            ASSERT_TRUE(choice.work);
            const bool heavy = choice.work->session == 1;
            const milliseconds cost = heavy ? milliseconds(40) : milliseconds(5);
            now += cost;
            const bool last = !heavy || choice.work->slice == 3;
            s.finished(*choice.work, cost, last ? PLAIN : SLICE, now);
        }
        s.acknowledge(1, 100);
        s.acknowledge(2, 100);
    }
    EXPECT_LT(s.interactiveScale(1), 1.0);
    EXPECT_DOUBLE_EQ(s.interactiveScale(2), 1.0);
}

// A slice waits for the window like any frame: the window is the client's.
TEST(FrameSchedulerTest, SlicesWaitForTheWindow) {
    FrameScheduler s({milliseconds(0), 1});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    auto first = s.next(now).work;
    ASSERT_TRUE(first);
    ASSERT_TRUE(s.reserveFrame(1));
    s.finished(*first, milliseconds(1), PLAIN, now);
    ASSERT_TRUE(s.requestStill(1, 2, false));
    EXPECT_FALSE(s.next(now).work);  // window full: not even a slice
    s.acknowledge(1, 1);
    auto item = runOne(s, now, {}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Final);
}

// The cap on pixels x samples per second: a session that keeps asking is
// held to the cap's rate (after the second's worth it starts with), and
// told when to come back, while another session is not held back.
TEST(FrameSchedulerTest, PixelSampleCapHoldsASessionToItsRate) {
    SchedulerOptions options{milliseconds(1000), 8};
    options.maxPixelSamplesPerSecond = 1e6;
    FrameScheduler s(options);
    s.addSession(1);
    s.addSession(2);
    auto now = Clock::now();
    const auto start = now;
    int frames = 0;
    for (int i = 0; i < 400 && now - start < std::chrono::seconds(3); ++i) {
        s.update(1, static_cast<std::uint32_t>(i + 1), now);
        auto choice = s.next(now);
        if (!choice.work) {
            ASSERT_TRUE(choice.wakeAt) << "a capped session must be told when to come back";
            EXPECT_GT(*choice.wakeAt, now);
            now = *choice.wakeAt;
            continue;
        }
        now += milliseconds(1);
        // Each frame draws 250000 pixel-samples: 4 per second at the cap.
        s.finished(*choice.work, milliseconds(1), {true, false, false, false, 250000.0}, now);
        s.acknowledge(1, 1000);
        ++frames;
    }
    // 3 s at 4 frames/s, plus the second's worth it began with (4), give or
    // take the frame in progress at either end.
    EXPECT_GE(frames, 14);
    EXPECT_LE(frames, 18);
    // The other session has its own credit: it is drawn at once, whatever
    // session 1 does.
    s.update(2, 1, now);
    bool drawn = false;
    for (int i = 0; i < 3 && !drawn; ++i) {
        auto item = s.next(now).work;
        if (!item) break;
        drawn = item->session == 2;
        s.finished(*item, milliseconds(1), {true, false, false, false, 250000.0}, now);
    }
    EXPECT_TRUE(drawn);
}

// Within its class a frame begun goes on first: a light session's
// interactive frame that needed two slices does not wait for the other
// sessions' interactive frames between its slices (which made the light
// client of the fairness bench 5x slower with 4 heavy neighbours).
TEST(FrameSchedulerTest, FrameInSlicesGoesOnBeforeNewFramesOfItsClass) {
    FrameScheduler s({milliseconds(1000), 8});
    for (std::uint64_t id : {1, 2, 3}) s.addSession(id);
    auto now = Clock::now();
    s.update(1, 1, now);
    auto item = runOne(s, now, {}, SLICE);  // 1's first slice
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    // The others want frames too and have used less.
    s.update(2, 1, now);
    s.update(3, 1, now);
    item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    EXPECT_EQ(item->slice, 1u);
    s.finished(*item, milliseconds(1), PLAIN, now);
    item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_NE(item->session, 1u);
}

// ... but a short interactive frame of a session that used less cuts in
// between the slices of another's interactive frame; a long one does not.
TEST(FrameSchedulerTest, AShortInteractiveFrameCutsInBetweenAnothersSlices) {
    FrameScheduler s({milliseconds(1000), 8});
    s.setSliceBudget(milliseconds(30));
    for (std::uint64_t id : {1, 2, 3}) s.addSession(id);
    auto now = Clock::now();
    // 2 draws 20 ms interactive frames, 3 draws 500 ms ones (its last).
    s.update(2, 1, now);
    runOne(s, now, {{2, milliseconds(20)}});
    s.update(3, 1, now);
    runOne(s, now, {{3, milliseconds(500)}});
    // 1 begins a long interactive frame in slices.
    s.update(1, 1, now);
    auto item = runOne(s, now, {{1, milliseconds(30)}}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    s.update(3, 2, now);  // long frames: waits for 1's frame
    item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u) << "a long frame cut in";
    s.finished(*item, milliseconds(30), SLICE, now);
    s.update(2, 2, now);  // a short frame: goes before 1's next slice
    item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u) << "the short frame waited for the whole long one";
    EXPECT_EQ(item->slice, 0u);
    s.finished(*item, milliseconds(20), PLAIN, now);
    item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 1u);
    EXPECT_EQ(item->slice, 2u);
}

// A still in slices that the session's own new input interrupts is drawn
// afresh after the input's interactive frame, not lost: the render service
// keeps one frame in slices per session, so the old continuation could
// never be finished (a screenshot that was never answered).
TEST(FrameSchedulerTest, AStillInterruptedByItsOwnInputIsDrawnAfterIt) {
    FrameScheduler s({milliseconds(1000), 4});
    s.addSession(1);
    auto now = Clock::now();
    s.update(1, 1, now);
    runOne(s, now, {});  // interactive
    ASSERT_TRUE(s.requestStill(1, 2, true));
    auto item = runOne(s, now, {{1, milliseconds(40)}}, SLICE);
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Still);
    s.update(1, 3, now);  // the user moves while the screenshot is drawn
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Interactive);
    item = runOne(s, now, {});
    ASSERT_TRUE(item);
    EXPECT_EQ(item->kind, WorkKind::Still) << "the screenshot was lost";
    EXPECT_EQ(item->slice, 0u) << "a continuation the service no longer holds";
    EXPECT_TRUE(item->screenshot);
    EXPECT_EQ(item->seq, 3u);  // it shows the state of the newest input
}

// Rule 7: with 4 heavy sessions (300 ms inputs) and a light one (20 ms) all
// wanting interactive frames, the light one goes first although it has used
// the most time; equal time would make it wait for all four (the fairness
// bench's light client at 6x its alone latency).
TEST(FrameSchedulerTest, ShortInteractiveFramesGoBeforeLongOnes) {
    FrameScheduler s({milliseconds(1000), 8});
    s.setSliceBudget(milliseconds(30));
    const std::uint64_t light = 9;  // after the heavy ones, so ties would go to them
    for (std::uint64_t id :
         {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{4}, light})
        s.addSession(id);
    auto now = Clock::now();
    const std::map<std::uint64_t, milliseconds> cost{{1, milliseconds(300)},
                                                     {2, milliseconds(300)},
                                                     {3, milliseconds(300)},
                                                     {4, milliseconds(300)},
                                                     {light, milliseconds(20)}};
    for (std::uint64_t id :
         {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{4}, light}) {
        s.update(id, 1, now);
        runOne(s, now, cost);
    }
    for (int frame = 2; frame < 12; ++frame) {
        for (std::uint64_t id :
             {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{4}, light})
            s.update(id, static_cast<std::uint32_t>(frame), now);
        auto item = runOne(s, now, cost);
        ASSERT_TRUE(item);
        EXPECT_EQ(item->session, light) << "frame " << frame << ": the light input waited";
    }
    EXPECT_GT(s.usedSeconds(light), s.usedSeconds(1));
}

// The cost rule 7 compares is the input's: a session drawing one 20 ms band
// of a 1 s batch per frame (WorkResult::inputCost) is not short.
TEST(FrameSchedulerTest, AnInputsWholeCostDecidesWhetherItIsShort) {
    FrameScheduler s({milliseconds(1000), 8});
    s.setSliceBudget(milliseconds(30));
    s.addSession(1);  // bands of a long batch
    s.addSession(2);  // short frames of its own
    auto now = Clock::now();
    WorkResult band = PLAIN;
    band.inputCost = std::chrono::seconds(1);
    s.update(1, 1, now);
    runOne(s, now, {{1, milliseconds(20)}}, band);
    s.update(2, 1, now);
    runOne(s, now, {{2, milliseconds(25)}});
    for (int i = 0; i < 5; ++i) runOne(s, now, {{2, milliseconds(25)}});  // 2 draws more
    s.update(1, 2, now);
    s.update(2, 2, now);
    auto item = s.next(now).work;
    ASSERT_TRUE(item);
    EXPECT_EQ(item->session, 2u) << "the band's own 20 ms made its session look short";
}

// Rule 7 is bounded: two light sessions that always want a frame do not
// starve a heavy one, even while its input keeps replacing its state.
TEST(FrameSchedulerTest, ALongInteractiveFrameWaitsAtMostItsDeferral) {
    SchedulerOptions options{milliseconds(1000), 8};
    options.longFrameDeferral = milliseconds(250);
    FrameScheduler s(options);
    s.setSliceBudget(milliseconds(30));
    for (std::uint64_t id : {1, 2, 3}) s.addSession(id);
    auto now = Clock::now();
    const std::map<std::uint64_t, milliseconds> cost{
        {1, milliseconds(20)}, {2, milliseconds(20)}, {3, milliseconds(400)}};
    for (std::uint64_t id : {1, 2, 3}) {
        s.update(id, 1, now);
        runOne(s, now, cost);
    }
    const auto asked = now;
    std::uint32_t seq = 2;
    s.update(3, seq, now);
    auto lastCamera = now;
    std::optional<Clock::time_point> heavyDrawn;
    for (int i = 0; i < 100 && !heavyDrawn; ++i) {
        s.update(1, seq, now);
        s.update(2, seq, now);
        if (now - lastCamera >= milliseconds(100)) {  // the heavy user keeps orbiting
            s.update(3, ++seq, now);
            lastCamera = now;
        }
        const auto began = now;
        auto item = runOne(s, now, cost);
        ASSERT_TRUE(item);
        if (item->session == 3) heavyDrawn = began;
    }
    ASSERT_TRUE(heavyDrawn) << "the heavy session starved";
    EXPECT_LE(*heavyDrawn - asked, milliseconds(250 + 20));
}

}  // namespace
}  // namespace obscura
