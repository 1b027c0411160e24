#pragma once
// Decides what the one render thread draws next, across all sessions. It
// holds no GL and no sockets, so its rules are unit-tested on the CPU alone
// (tests/unit/FrameSchedulerTest.cpp):
//
// 1. Flow control: a session whose window (frames reserved and not yet
//    acknowledged) is full gets nothing until an ack frees a slot.
// 2. Priority: interactive frames of any session come before final frames,
//    stills, screenshots and refinement passes of any session.
// 3. Fairness: within a class the session that has used the least render
//    time goes first (start-time fair queuing: each slice is charged its
//    measured time against a virtual clock, the charge of the work taken
//    last). A session that had nothing to do starts again at the virtual
//    clock, and so does a new one: no old credit to hog the thread with,
//    and no old debt to wait out (a user who rendered alone for an hour is
//    not starved by the ones who just came).
//
// 4. Admission under load: while other sessions want work too, a session
//    whose interactive frames take longer than `interactiveBudget` and more
//    than twice the cheapest of theirs has its interactive scale lowered
//    step by step (to `minInteractiveScale` at most), and raised again once
//    its frames are cheap or it is alone, so one heavy viewport cannot make
//    every other user wait, and sessions of equal cost keep theirs.
//
// 5. Slices: a long frame is drawn as a sequence of bounded slices (bands
//    of rows), each a turn of its own, so work of a more urgent class
//    (interactive frames of others before a still) comes between them;
//    within its class a frame begun goes on before new ones, but for a
//    short interactive frame (the session's last took at most two slice
//    budgets) of a session that used less, which cuts in between the slices
//    of another's. A frame once begun is finished, except a final frame or
//    refinement pass whose state a new input replaced: that one is dropped.
//
// 6. Cap: a session may draw at most `maxPixelSamplesPerSecond` (a token
//    bucket holding one second's worth): one over it waits, whatever the
//    load, until its credit is back.
//
// 7. Short frames first: among interactive frames, those of sessions whose
//    last input cost at most SHORT_FRAME_SLICES slice budgets go before the
//    others', whatever their render time so far, so a light viewer waits
//    about one slice however many heavy ones share the thread. Equal time
//    (rule 3) would hold it to 1/N of the thread, which a user who orbits
//    feels as a frame every N slices. Bounded: a long interactive frame
//    that has waited `longFrameDeferral` since its oldest unanswered input
//    goes first, so a heavy session gets a frame at least that often
//    however many light ones there are. The cost of an input is the whole frame's (all its slices,
//    or the whole batch of a method that spreads one over several frames:
//    WorkResult::inputCost).
//
// A session's state versions live here: update() makes a new version, owed
// an interactive frame at once, then a final frame once the session has been
// quiet for `idle`, then refinement passes while its method reports them.
// Not thread-safe: the render service calls it under its own lock.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <vector>

namespace obscura {

// In order of priority.
enum class WorkKind : std::uint8_t { Interactive, Final, Still, Refinement };

const char* workKindName(WorkKind kind);

struct WorkItem {
    std::uint64_t session = 0;
    WorkKind kind = WorkKind::Interactive;
    std::uint64_t version = 0;  // the state version it draws
    std::uint32_t seq = 0;      // the input it answers
    bool screenshot = false;    // Still only: PNG and checksum
    std::uint16_t pass = 0;     // Final and Refinement: the progressive pass
    double scale = 1.0;         // Interactive: factor on the session's interactive scale
    // 0: a frame begins. k > 0: the frame begun k slices ago goes on (the
    // render service keeps its state and the rows drawn so far).
    std::uint32_t slice = 0;
};

// What came of a WorkItem, for finished().
struct WorkResult {
    bool rendered = false;
    bool progressive = false;  // the method reported a sample count
    bool converged = false;
    // One slice of a longer frame was drawn; the rest is owed (a
    // continuation of the same item, competing like any other work).
    bool partial = false;
    // Pixels times ray samples drawn, charged against the session's cap.
    double pixelSamples = 0.0;
    // The render time the input costs in all, when it is more than this
    // item's slices (a reference method draws one band of its batch per
    // frame): rules 4 and 7 compare it. Zero: the frame's own time.
    std::chrono::nanoseconds inputCost{};
};

// Rule 7: an input costing at most this many slice budgets is short.
inline constexpr int SHORT_FRAME_SLICES = 4;

struct SchedulerOptions {
    std::chrono::milliseconds idle{150};  // quiet time before the final frame
    std::uint32_t maxFramesInFlight = 2;  // each session's window
    // An interactive frame slower than this, while others wait, lowers the
    // session's interactive scale (config `interactive_budget_ms`).
    std::chrono::milliseconds interactiveBudget{50};
    double minInteractiveScale = 0.25;
    // Each session's cap on pixels times ray samples drawn per second
    // (config `security.max_pixel_samples_per_s`); 0: no cap.
    double maxPixelSamplesPerSecond = 0.0;
    // Rule 7's bound: the longest a long interactive frame waits behind
    // short ones before it competes by render time used.
    std::chrono::milliseconds longFrameDeferral{250};
};

class FrameScheduler {
  public:
    using Clock = std::chrono::steady_clock;

    explicit FrameScheduler(SchedulerOptions options = {}) : mOptions(options) {}

    // The render time of one slice (known once the render thread knows its
    // GPU); 0: frames are not sliced, and no frame cuts in (rule 5).
    void setSliceBudget(Clock::duration budget) { mSliceBudget = budget; }

    void addSession(std::uint64_t session);
    void removeSession(std::uint64_t session);
    bool hasSession(std::uint64_t session) const { return mSessions.count(session) != 0; }

    // A new state as of input `seq`; any state not yet drawn is replaced.
    void update(std::uint64_t session, std::uint32_t seq, Clock::time_point now);
    // One full-quality frame of the current state. False: one is waiting
    // already (a session has at most one still waiting and one being drawn).
    bool requestStill(std::uint64_t session, std::uint32_t seq, bool screenshot);
    // The current state needs its final frame again (background work that
    // the last one waited for is done).
    void redrawFinal(std::uint64_t session);

    // The window. reserveFrame: a slot and its frame id, or nothing when full.
    std::optional<std::uint32_t> reserveFrame(std::uint64_t session);
    std::uint32_t framesInFlight(std::uint64_t session) const;
    bool windowOpen(std::uint64_t session) const;
    // The client read every frame up to `frameId` (frame_ack).
    void acknowledge(std::uint64_t session, std::uint32_t frameId);
    // One frame will never reach the client (encode failed, dropped).
    void release(std::uint64_t session, std::uint32_t frameId);

    struct Choice {
        std::optional<WorkItem> work;
        // Nothing to do now: when something becomes due (a final frame after
        // the idle time), if ever without new input.
        std::optional<Clock::time_point> wakeAt;
    };
    // The next work, taken: the session has it in flight until finished().
    Choice next(Clock::time_point now);
    // The item's render took `used`; `now` is when it ended.
    void finished(const WorkItem& item, Clock::duration used, const WorkResult& result,
                  Clock::time_point now);

    // Interactive versions that waited on a full window (counted once each),
    // in all and of one session.
    std::uint64_t framesBlocked() const { return mFramesBlocked; }
    std::uint64_t framesBlocked(std::uint64_t session) const;
    // The render time charged to a session so far (fairness), in seconds.
    double usedSeconds(std::uint64_t session) const;
    // The factor admission puts on the session's interactive scale now.
    double interactiveScale(std::uint64_t session) const;

  private:
    struct Session {
        std::uint64_t version = 0;
        std::uint64_t shownVersion = 0;  // last version drawn at any quality
        std::uint64_t finalVersion = 0;  // last version drawn at full quality
        std::uint32_t seq = 0;
        Clock::time_point lastUpdate{};
        // The oldest input not yet drawn at any quality (rule 7's wait):
        // input that keeps replacing an undrawn state keeps its place.
        Clock::time_point unansweredSince{};
        // When the last interactive frame ended: the idle period runs from the
        // later of the two, so a render slower than `idle` is not followed by
        // a final frame before the client could react to it.
        Clock::time_point lastInteractive{};
        // When it last had input or wanted work: another session's frame that
        // overlaps this (or ends within a second of it) was contended.
        Clock::time_point lastDemand{};
        Clock::duration lastInteractiveCost{};  // render time of its last interactive frame
        // The frame being drawn in slices: the item its next slice is, and
        // the render time of its slices so far.
        std::optional<WorkItem> continuation;
        Clock::duration slicesCost{};
        std::optional<std::pair<std::uint32_t, bool>> still;  // seq, screenshot
        bool refining = false;
        std::uint16_t pass = 0;
        bool blockedCounted = false;
        std::uint64_t blocked = 0;
        bool busy = false;                          // an item of it is being drawn
        double used = 0.0;                          // charged render time, seconds (fairness)
        double scale = 1.0;                         // admission's factor on its interactive scale
        double credit = 0.0;                        // the cap's token bucket, in pixel-samples
        std::optional<Clock::time_point> creditAt;  // when `credit` was last brought up to date
        std::set<std::uint32_t> outstanding;
        std::uint32_t nextFrameId = 0;
    };

    // What the session wants now, if anything; `wakeAt` learns of a final
    // frame not yet due.
    std::optional<WorkKind> wanted(Session& s, Clock::time_point now,
                                   std::optional<Clock::time_point>& wakeAt);
    // Whether the session is over its cap now (then `wakeAt` learns when it
    // is under it again); brings its credit up to date.
    bool overCap(Session& s, Clock::time_point now, std::optional<Clock::time_point>& wakeAt) const;
    void refill(Session& s, Clock::time_point now) const;
    // What the session's own state asks for, continuations aside.
    std::optional<WorkKind> wantedFresh(Session& s, Clock::time_point now,
                                        std::optional<Clock::time_point>& wakeAt) const;
    WorkItem take(std::uint64_t id, Session& s, WorkKind kind);
    struct Candidate {
        std::uint64_t id = 0;
        Session* session = nullptr;
        WorkKind kind = WorkKind::Interactive;
    };
    // The work to draw next among the sessions that want some (rules 5, 7).
    const Candidate* choose(const std::vector<Candidate>& candidates, Clock::time_point now) const;
    // Rule 5 among the candidates that `admit` lets in.
    template <typename Admit>
    const Candidate* chooseAmong(const std::vector<Candidate>& candidates, Admit admit) const;
    // Its interactive frames are short: the last took at most two slices.
    bool drawsShortFrames(const Session& s) const;
    // Rule 7's measure: its last input cost at most SHORT_FRAME_SLICES slices.
    bool answersInputQuickly(const Session& s) const;
    // After an interactive frame that took `used` and ended at `now`:
    // admission's new factor.
    void adjustScale(std::uint64_t id, Session& s, Clock::duration used, Clock::time_point now);
    // The cheapest last interactive frame among the sessions other than
    // `id` that wanted work since `since`; nothing when none did.
    std::optional<Clock::duration> cheapestOtherDemand(std::uint64_t id,
                                                       Clock::time_point since) const;

    SchedulerOptions mOptions;
    Clock::duration mSliceBudget{};
    std::map<std::uint64_t, Session> mSessions;
    std::set<std::uint64_t> mActive;  // sessions that wanted work at the last next()
    double mVirtualTime = 0.0;        // charge of the work taken last (never decreases)
    std::uint64_t mFramesBlocked = 0;
};

}  // namespace obscura
