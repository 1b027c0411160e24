#include "obscura/session/FrameScheduler.h"

#include <algorithm>
#include <limits>

namespace obscura {

const char* workKindName(WorkKind kind) {
    switch (kind) {
        case WorkKind::Interactive:
            return "interactive";
        case WorkKind::Final:
            return "final";
        case WorkKind::Still:
            return "still";
        case WorkKind::Refinement:
            return "refinement";
    }
    return "unknown";
}

void FrameScheduler::addSession(std::uint64_t session) {
    mSessions.try_emplace(session);
}

void FrameScheduler::removeSession(std::uint64_t session) {
    mSessions.erase(session);
    mActive.erase(session);
}

void FrameScheduler::update(std::uint64_t session, std::uint32_t seq, Clock::time_point now) {
    auto it = mSessions.find(session);
    if (it == mSessions.end()) return;
    Session& s = it->second;
    if (s.version == s.shownVersion) s.unansweredSince = now;
    ++s.version;
    s.seq = seq;
    s.lastUpdate = now;
    s.lastDemand = now;
    s.blockedCounted = false;
    s.refining = false;
    s.pass = 0;
}

bool FrameScheduler::requestStill(std::uint64_t session, std::uint32_t seq, bool screenshot) {
    auto it = mSessions.find(session);
    if (it == mSessions.end() || it->second.still) return false;
    it->second.still = std::make_pair(seq, screenshot);
    return true;
}

void FrameScheduler::redrawFinal(std::uint64_t session) {
    auto it = mSessions.find(session);
    if (it == mSessions.end()) return;
    // The redrawn final frame begins its refinement again: its passes
    // would otherwise go on from those of the image it replaces.
    it->second.finalVersion = 0;
    it->second.refining = false;
    it->second.pass = 0;
}

std::optional<std::uint32_t> FrameScheduler::reserveFrame(std::uint64_t session) {
    auto it = mSessions.find(session);
    if (it == mSessions.end() || !windowOpen(session)) return std::nullopt;
    Session& s = it->second;
    const std::uint32_t id = ++s.nextFrameId;
    s.outstanding.insert(id);
    return id;
}

std::uint32_t FrameScheduler::framesInFlight(std::uint64_t session) const {
    auto it = mSessions.find(session);
    return it == mSessions.end() ? 0 : static_cast<std::uint32_t>(it->second.outstanding.size());
}

bool FrameScheduler::windowOpen(std::uint64_t session) const {
    return framesInFlight(session) < mOptions.maxFramesInFlight;
}

void FrameScheduler::acknowledge(std::uint64_t session, std::uint32_t frameId) {
    auto it = mSessions.find(session);
    if (it == mSessions.end()) return;
    auto& outstanding = it->second.outstanding;
    outstanding.erase(outstanding.begin(), outstanding.upper_bound(frameId));
}

void FrameScheduler::release(std::uint64_t session, std::uint32_t frameId) {
    if (auto it = mSessions.find(session); it != mSessions.end())
        it->second.outstanding.erase(frameId);
}

void FrameScheduler::refill(Session& s, Clock::time_point now) const {
    const double rate = mOptions.maxPixelSamplesPerSecond;
    if (!s.creditAt) s.credit = rate;  // a new session starts with a second's worth
    const double elapsed =
        s.creditAt ? std::chrono::duration<double>(now - *s.creditAt).count() : 0.0;
    s.credit = std::min(rate, s.credit + rate * std::max(elapsed, 0.0));
    s.creditAt = now;
}

bool FrameScheduler::overCap(Session& s, Clock::time_point now,
                             std::optional<Clock::time_point>& wakeAt) const {
    const double rate = mOptions.maxPixelSamplesPerSecond;
    if (!(rate > 0.0)) return false;
    refill(s, now);
    if (s.credit >= 0.0) return false;
    const auto back = now + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(-s.credit / rate));
    if (!wakeAt || back < *wakeAt) wakeAt = back;
    return true;
}

std::optional<WorkKind> FrameScheduler::wanted(Session& s, Clock::time_point now,
                                               std::optional<Clock::time_point>& wakeAt) {
    if (s.busy || overCap(s, now, wakeAt)) return std::nullopt;
    if (s.continuation) {
        // A full-quality frame of a state that input replaced is of no use.
        const WorkKind kind = s.continuation->kind;
        const bool fullQuality = kind == WorkKind::Final || kind == WorkKind::Refinement;
        if (fullQuality && s.continuation->version != s.version) {
            s.continuation.reset();
            s.slicesCost = {};
        }
    }
    const std::optional<WorkKind> fresh = wantedFresh(s, now, wakeAt);
    if (!s.continuation) return fresh;
    // The frame in slices goes on unless something more urgent is owed (a
    // still waits behind the interactive frame of a new input).
    return fresh && *fresh < s.continuation->kind ? *fresh : s.continuation->kind;
}

std::optional<WorkKind> FrameScheduler::wantedFresh(
    Session& s, Clock::time_point now, std::optional<Clock::time_point>& wakeAt) const {
    if (s.version == 0) return std::nullopt;
    if (s.version != s.shownVersion) return WorkKind::Interactive;
    if (s.finalVersion != s.version) {
        const auto due = std::max(s.lastUpdate, s.lastInteractive) + mOptions.idle;
        if (now >= due) return WorkKind::Final;
        if (!wakeAt || due < *wakeAt) wakeAt = due;
    }
    if (s.still) return WorkKind::Still;
    // Refinement waits for the final frame: it continues that frame's passes.
    if (s.refining && s.finalVersion == s.version) return WorkKind::Refinement;
    return std::nullopt;
}

FrameScheduler::Choice FrameScheduler::next(Clock::time_point now) {
    Choice choice;
    std::set<std::uint64_t> active;
    std::vector<Candidate> candidates;
    for (auto& [id, s] : mSessions) {
        const std::optional<WorkKind> kind = wanted(s, now, choice.wakeAt);
        if (!kind) continue;
        active.insert(id);
        s.lastDemand = now;
        // Back from idle (or new): at the virtual clock, neither ahead nor behind.
        if (mActive.count(id) == 0) s.used = mVirtualTime;
        if (!windowOpen(id)) {
            if (*kind == WorkKind::Interactive && !s.blockedCounted) {
                s.blockedCounted = true;
                ++s.blocked;
                ++mFramesBlocked;
            }
            continue;
        }
        candidates.push_back({id, &s, *kind});
    }
    mActive = std::move(active);
    const Candidate* best = choose(candidates, now);
    if (!best) return choice;
    mVirtualTime = std::max(mVirtualTime, best->session->used);
    choice.work = take(best->id, *best->session, best->kind);
    return choice;
}

const FrameScheduler::Candidate* FrameScheduler::choose(const std::vector<Candidate>& candidates,
                                                        Clock::time_point now) const {
    // Rule 7: long interactive frames that waited their deferral, then
    // short ones, then everything by rules 2, 3 and 5.
    const Candidate* overdue = chooseAmong(candidates, [&](const Candidate& c) {
        return c.kind == WorkKind::Interactive && !answersInputQuickly(*c.session) &&
               now - c.session->unansweredSince >= mOptions.longFrameDeferral;
    });
    if (overdue) return overdue;
    const Candidate* quick = chooseAmong(candidates, [this](const Candidate& c) {
        return c.kind == WorkKind::Interactive && answersInputQuickly(*c.session);
    });
    return quick ? quick : chooseAmong(candidates, [](const Candidate&) { return true; });
}

template <typename Admit>
const FrameScheduler::Candidate* FrameScheduler::chooseAmong(
    const std::vector<Candidate>& candidates, Admit admit) const {
    // The most urgent class first. Within it a frame begun goes on first:
    // slicing lets the more urgent classes in between, not every frame of
    // its own class (which would make a cheap interactive frame that needed
    // two slices wait for every other session's frame in between). A short
    // interactive frame of a session that used less cuts in all the same: it
    // delays the begun frame by about a slice, where waiting would cost it
    // the whole long frame. Otherwise the session that used least goes.
    const Candidate* begun = nullptr;
    const Candidate* fresh = nullptr;
    const Candidate* shortFresh = nullptr;
    auto less = [](const Candidate* a, const Candidate& b) {
        return !a || b.kind < a->kind || (b.kind == a->kind && b.session->used < a->session->used);
    };
    for (const Candidate& c : candidates) {
        if (!admit(c)) continue;
        const bool goesOn = c.session->continuation && c.session->continuation->kind == c.kind;
        if (goesOn && less(begun, c)) begun = &c;
        if (!goesOn && less(fresh, c)) fresh = &c;
        if (!goesOn && c.kind == WorkKind::Interactive && drawsShortFrames(*c.session) &&
            less(shortFresh, c))
            shortFresh = &c;
    }
    if (!begun) return fresh;
    if (fresh && fresh->kind < begun->kind) return fresh;
    if (!fresh || fresh->kind > begun->kind) return begun;
    if (shortFresh && shortFresh->kind == begun->kind &&
        shortFresh->session->used < begun->session->used)
        return shortFresh;
    return begun;
}

bool FrameScheduler::drawsShortFrames(const Session& s) const {
    return mSliceBudget > Clock::duration::zero() && s.lastInteractiveCost > Clock::duration{} &&
           s.lastInteractiveCost <= 2 * mSliceBudget;
}

bool FrameScheduler::answersInputQuickly(const Session& s) const {
    return mSliceBudget > Clock::duration::zero() && s.lastInteractiveCost > Clock::duration{} &&
           s.lastInteractiveCost <= SHORT_FRAME_SLICES * mSliceBudget;
}

WorkItem FrameScheduler::take(std::uint64_t id, Session& s, WorkKind kind) {
    if (s.continuation && s.continuation->kind == kind) {
        WorkItem item = *s.continuation;
        s.continuation.reset();
        s.busy = true;
        return item;
    }
    // A more urgent frame of its own goes before a still in slices (its
    // input's interactive frame, say). The render service keeps one frame
    // in slices per session, so the still is asked for again and drawn
    // afresh after it; kept as a continuation it could never be finished,
    // and the client would wait for it for ever.
    if (s.continuation && s.continuation->kind == WorkKind::Still) {
        if (!s.still) s.still = std::make_pair(s.continuation->seq, s.continuation->screenshot);
        s.continuation.reset();
        s.slicesCost = {};
    }
    WorkItem item;
    item.session = id;
    item.kind = kind;
    item.version = s.version;
    item.seq = s.seq;
    switch (kind) {
        case WorkKind::Interactive:
            item.scale = s.scale;
            break;
        case WorkKind::Still:
            item.seq = std::max(s.still->first, s.seq);
            item.screenshot = s.still->second;
            s.still.reset();
            break;
        case WorkKind::Final:
        case WorkKind::Refinement:
            s.finalVersion = s.version;
            item.pass = s.pass;
            break;
    }
    s.shownVersion = s.version;
    s.busy = true;
    return item;
}

void FrameScheduler::finished(const WorkItem& item, Clock::duration used, const WorkResult& result,
                              Clock::time_point now) {
    auto it = mSessions.find(item.session);
    if (it == mSessions.end()) return;
    Session& s = it->second;
    s.busy = false;
    s.used += std::chrono::duration<double>(used).count();
    if (mOptions.maxPixelSamplesPerSecond > 0.0) {
        refill(s, now);
        s.credit -= std::max(result.pixelSamples, 0.0);
    }
    if (result.partial) {
        s.continuation = item;
        ++s.continuation->slice;
        s.slicesCost += used;
        return;
    }
    // The frame's cost is that of all its slices, the input's maybe more.
    used += s.slicesCost;
    s.slicesCost = {};
    if (item.kind == WorkKind::Interactive) {
        s.lastInteractive = now;
        adjustScale(item.session, s, std::max<Clock::duration>(used, result.inputCost), now);
    }
    const bool fullQuality = item.kind == WorkKind::Final || item.kind == WorkKind::Refinement;
    // Unless an input arrived meanwhile (which starts over), a progressive
    // full-quality pass asks for the next one.
    if (fullQuality && s.version == item.version) {
        s.refining = result.rendered && result.progressive && !result.converged;
        if (s.refining) s.pass = static_cast<std::uint16_t>(item.pass + 1);
    }
}

std::optional<FrameScheduler::Clock::duration> FrameScheduler::cheapestOtherDemand(
    std::uint64_t id, Clock::time_point since) const {
    std::optional<Clock::duration> cheapest;
    for (const auto& [other, s] : mSessions) {
        // Not yet measured (no interactive frame so far): no cost to compare.
        if (other == id || s.lastDemand < since || s.lastInteractiveCost == Clock::duration{})
            continue;
        if (!cheapest || s.lastInteractiveCost < *cheapest) cheapest = s.lastInteractiveCost;
    }
    return cheapest;
}

void FrameScheduler::adjustScale(std::uint64_t id, Session& s, Clock::duration used,
                                 Clock::time_point now) {
    constexpr double STEP = 0.8;  // on the side: 0.64x the pixels per step
    s.lastInteractiveCost = used;
    // Contended: someone else had input while this frame was drawn (or in
    // the second before), so this frame made them wait. A light client that
    // asks only between heavy frames is seen too.
    const auto others = cheapestOtherDemand(id, now - used - std::chrono::seconds(1));
    const auto budget = std::chrono::duration_cast<Clock::duration>(mOptions.interactiveBudget);
    const bool heavier = others && used > budget && used > 2 * *others;
    if (heavier)
        s.scale = std::max(mOptions.minInteractiveScale, s.scale * STEP);
    else if (!others || used * 2 < budget || used < *others)
        s.scale = std::min(1.0, s.scale / STEP);
}

double FrameScheduler::interactiveScale(std::uint64_t session) const {
    auto it = mSessions.find(session);
    return it == mSessions.end() ? 1.0 : it->second.scale;
}

std::uint64_t FrameScheduler::framesBlocked(std::uint64_t session) const {
    auto it = mSessions.find(session);
    return it == mSessions.end() ? 0 : it->second.blocked;
}

double FrameScheduler::usedSeconds(std::uint64_t session) const {
    auto it = mSessions.find(session);
    return it == mSessions.end() ? 0.0 : it->second.used;
}

}  // namespace obscura
