// The lhist method's background preprocessing against a real obscura-server
// (PROTOCOL.md `progress`, `cancel_task`): progress with a task id and a
// rising fraction, then a fresh final frame; a second session and a
// restarted server reuse the result (memory, then disk cache); cancel_task
// stops the task with an error, and the session carries on. Viewers of a
// shared session get the owner's task progress and its end, but cannot
// cancel it. Background jobs are limited (docs/security.md): a cancel
// or a session that leaves ends only that session's wait, a job nobody
// waits for stops and its key starts again, a full job queue refuses.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <stdlib.h>

#include "ServerProcess.h"
#include "SessionTestSupport.h"
#include "obscura/client/Client.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using test::SESSION_TIMEOUT;

using test::connectTo;
using test::nextAckedFrame;
using test::nextError;
using test::openSmallPhantom;
using test::orbit;

// A private cache directory, removed afterwards.
class CacheDir {
  public:
    CacheDir() {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "obscura-lhist-test-XXXXXX").string();
        if (mkdtemp(pattern.data()) != nullptr) mPath = pattern;
    }
    ~CacheDir() {
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    const std::filesystem::path& path() const { return mPath; }
    int files() const {
        int n = 0;
        for (const auto& e : std::filesystem::directory_iterator(mPath))
            n += e.path().extension() == ".lhist" ? 1 : 0;
        return n;
    }

  private:
    std::filesystem::path mPath;
};

p::SetMethod lhist(int radius, int clusters) {
    p::SetMethod m;
    m.name = "lhist";
    m.parameters = {{"radius", radius}, {"clusters", clusters}};
    return m;
}

struct Observed {
    std::vector<p::Progress> progress;  // task progress (task_id != 0), in order
    std::vector<p::ErrorMessage> errors;
    int framesAfterDone = 0;
    bool finalAfterDone = false;
};

// Reads messages and frames (acknowledging frames) until a final frame
// follows the task's "done" progress, or an error, or `timeout`.
Observed watch(Client& c, std::chrono::milliseconds timeout, bool stopOnFirstProgress = false) {
    Observed seen;
    bool done = false;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(200ms);
        if (!item) continue;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId != 0) {
                seen.progress.push_back(*pr);
                if (pr->fraction >= 1.0) done = true;
                if (stopOnFirstProgress) return seen;
            }
            if (auto* e = std::get_if<p::ErrorMessage>(m)) {
                seen.errors.push_back(*e);
                return seen;
            }
            continue;
        }
        auto* frame = std::get_if<ReceivedFrame>(&*item);
        if (!frame) continue;
        c.send(p::FrameAck{0, frame->header.frameId});
        if (done) {
            ++seen.framesAfterDone;
            if (frame->header.flags & p::FRAME_FINAL) {
                seen.finalAfterDone = true;
                return seen;
            }
        }
    }
    return seen;
}

// A final frame for the current state with no task progress before it.
bool finalFrameWithoutProgress(Client& c, int* progressSeen) {
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(200ms);
        if (!item) continue;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId != 0) ++*progressSeen;
            continue;
        }
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
            c.send(p::FrameAck{0, frame->header.frameId});
            if (frame->header.flags & p::FRAME_FINAL) return true;
        }
    }
    return false;
}

std::unique_ptr<Client> joinAsViewer(const test::ServerProcess& server, const std::string& id) {
    auto v = connectTo(server);
    EXPECT_TRUE(v->handshake().ok());
    v->send(p::JoinSession{0, id, p::SessionRole::Viewer});
    EXPECT_TRUE(v->waitMessage("session_joined", SESSION_TIMEOUT).has_value());
    return v;
}

// Task progress (task_id != 0) until one with fraction 1, and errors, read
// without acknowledging a frame; `frames` counts the frames on the way.
std::vector<p::Progress> progressUntilEnd(Client& c, std::vector<p::ErrorMessage>& errors,
                                          int& frames) {
    std::vector<p::Progress> seen;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(200ms);
        if (!item) continue;
        if (std::holds_alternative<ReceivedFrame>(*item)) {
            ++frames;
            continue;
        }
        auto* m = std::get_if<p::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* e = std::get_if<p::ErrorMessage>(m)) errors.push_back(*e);
        if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId != 0) {
            seen.push_back(*pr);
            if (pr->fraction >= 1.0) break;
        }
    }
    return seen;
}

TEST(LhistSessionGLTest, ProgressThenFinalFrameThenCacheReusedAcrossSessionsAndRestart) {
    CacheDir cache;
    ASSERT_FALSE(cache.path().empty());
    const std::vector<std::string> args = {"--lhist-cache", cache.path().string()};
    {
        test::ServerProcess server(args);
        ASSERT_TRUE(server.ok());
        auto c = openSmallPhantom(server);
        c->send(orbit(30.0));
        c->send(lhist(4, 256));
        const Observed seen = watch(*c, SESSION_TIMEOUT);
        ASSERT_TRUE(seen.errors.empty()) << seen.errors.front().message;
        ASSERT_GE(seen.progress.size(), 2u) << "expected progress while running and at the end";
        const std::uint32_t task = seen.progress.front().taskId;
        for (std::size_t i = 0; i < seen.progress.size(); ++i) {
            EXPECT_EQ(seen.progress[i].taskId, task);
            EXPECT_NE(seen.progress[i].message.find("lhist preprocessing"), std::string::npos);
            if (i > 0) {
                EXPECT_GE(seen.progress[i].fraction, seen.progress[i - 1].fraction);
            }
        }
        EXPECT_LT(seen.progress.front().fraction, 1.0);
        EXPECT_EQ(seen.progress.back().fraction, 1.0);
        EXPECT_TRUE(seen.finalAfterDone) << "no final frame after the task finished";
        EXPECT_EQ(cache.files(), 1);

        // Another session, same volume and parameters: ready at once.
        auto other = openSmallPhantom(server);
        other->send(orbit(60.0));
        other->send(lhist(4, 256));
        int progress = 0;
        EXPECT_TRUE(finalFrameWithoutProgress(*other, &progress));
        EXPECT_EQ(progress, 0);
        EXPECT_EQ(server.stop(), 0);
    }
    // A restarted server loads it from disk instead of computing it again:
    // its task (if it shows at all) never reaches the compute stages.
    test::ServerProcess server(args);
    ASSERT_TRUE(server.ok());
    auto c = openSmallPhantom(server);
    c->send(orbit(30.0));
    c->send(lhist(4, 256));
    const auto start = std::chrono::steady_clock::now();
    int frames = 0;
    bool sawFinal = false;
    std::vector<p::Progress> progress;
    while (std::chrono::steady_clock::now() - start < 20s && !sawFinal) {
        auto item = c->receive(200ms);
        if (!item) continue;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId != 0)
                progress.push_back(*pr);
            continue;
        }
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
            ++frames;
            c->send(p::FrameAck{0, frame->header.frameId});
            sawFinal = (frame->header.flags & p::FRAME_FINAL) != 0 &&
                       (progress.empty() || progress.back().fraction >= 1.0);
        }
    }
    EXPECT_TRUE(sawFinal);
    for (const p::Progress& pr : progress) {
        EXPECT_EQ(pr.message.find("clustering"), std::string::npos) << pr.message;
        EXPECT_EQ(pr.message.find("assigning"), std::string::npos) << pr.message;
    }
    EXPECT_EQ(cache.files(), 1);
    EXPECT_EQ(server.stop(), 0);
}

TEST(LhistSessionGLTest, CancelTaskStopsThePreprocessingAndTheSessionCarriesOn) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    auto c = openSmallPhantom(server);
    c->send(orbit(30.0));
    // nc = 2048 on all 32^3 voxels: tens of seconds of clustering here.
    c->send(lhist(4, 2048));
    const Observed first = watch(*c, SESSION_TIMEOUT, true);
    ASSERT_EQ(first.progress.size(), 1u);
    const std::uint32_t task = first.progress.front().taskId;
    ASSERT_LT(first.progress.front().fraction, 1.0);

    // Unknown tasks are not_found.
    c->send(p::CancelTask{0, task + 1000});
    auto refused = nextError(*c);
    ASSERT_TRUE(refused.has_value());
    EXPECT_EQ(refused->code, p::ErrorCode::NotFound);

    const auto cancelledAt = std::chrono::steady_clock::now();
    c->send(p::CancelTask{0, task});
    const Observed after = watch(*c, SESSION_TIMEOUT);
    ASSERT_EQ(after.errors.size(), 1u);
    EXPECT_NE(after.errors.front().message.find("cancelled"), std::string::npos)
        << after.errors.front().message;
    EXPECT_LT(std::chrono::steady_clock::now() - cancelledAt, 10s) << "cancel took too long";
    for (const p::Progress& pr : after.progress) EXPECT_LT(pr.fraction, 1.0);
    EXPECT_EQ(cache.files(), 0);

    // Frames keep coming (with the method's fallback shading), and a second
    // cancel of the same task is refused.
    c->send(orbit(50.0));
    EXPECT_TRUE(nextAckedFrame(*c).has_value());
    c->send(p::CancelTask{0, task});
    auto again = nextError(*c);
    ASSERT_TRUE(again.has_value());
    EXPECT_EQ(again->code, p::ErrorCode::NotFound);
    EXPECT_EQ(server.stop(), 0);
}

TEST(LhistSessionGLTest, ClientVanishingMidPreprocessingHurtsNothing) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    {
        auto c = openSmallPhantom(server);
        c->send(orbit(30.0));
        c->send(lhist(3, 64));
        const Observed first = watch(*c, SESSION_TIMEOUT, true);
        ASSERT_EQ(first.progress.size(), 1u);
    }  // gone without bye while the task runs
    // Its job stopped with it (nobody else waited); a new session starts it
    // again and gets the result.
    auto c = openSmallPhantom(server);
    c->send(orbit(30.0));
    c->send(lhist(3, 64));
    const Observed seen = watch(*c, SESSION_TIMEOUT);
    EXPECT_TRUE(seen.errors.empty());
    int dummy = 0;
    if (!seen.finalAfterDone) {
        EXPECT_TRUE(finalFrameWithoutProgress(*c, &dummy));
    }
    EXPECT_TRUE(server.running());
    EXPECT_EQ(server.stop(), 0);
}

TEST(LhistSessionGLTest, ViewersGetTheOwnersProgressEvenWithAFullWindow) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    std::string id;
    auto owner = openSmallPhantom(server, &id);
    id = test::shareToken(*owner);  // viewers join with a share token
    ASSERT_FALSE(id.empty());
    auto acking = joinAsViewer(server, id);
    auto stalled = joinAsViewer(server, id);  // never acks a frame
    owner->send(orbit(30.0));
    owner->send(lhist(4, 256));
    auto ownerSeen = std::async(std::launch::async, [&] { return watch(*owner, SESSION_TIMEOUT); });
    const Observed viewerSeen = watch(*acking, SESSION_TIMEOUT);
    std::vector<p::ErrorMessage> stalledErrors;
    int stalledFrames = 0;
    const auto stalledProgress = progressUntilEnd(*stalled, stalledErrors, stalledFrames);
    const Observed mine = ownerSeen.get();

    ASSERT_TRUE(mine.errors.empty()) << mine.errors.front().message;
    ASSERT_GE(mine.progress.size(), 2u);
    const std::uint32_t task = mine.progress.front().taskId;
    ASSERT_TRUE(viewerSeen.errors.empty()) << viewerSeen.errors.front().message;
    ASSERT_GE(viewerSeen.progress.size(), 2u) << "the viewer got no task progress";
    for (const p::Progress& pr : viewerSeen.progress) {
        EXPECT_EQ(pr.taskId, task);
        EXPECT_FALSE(pr.seq.has_value()) << "the owner's input seq leaked to the viewer";
        EXPECT_NE(pr.message.find("lhist preprocessing"), std::string::npos) << pr.message;
    }
    EXPECT_LT(viewerSeen.progress.front().fraction, 1.0);
    EXPECT_EQ(viewerSeen.progress.back().fraction, 1.0);
    EXPECT_EQ(viewerSeen.progress.back().message, "lhist preprocessing: done");
    EXPECT_TRUE(viewerSeen.finalAfterDone) << "the viewer got no final frame after the task";

    // Progress is outside the flow-control window: the viewer that never
    // acks got at most its window of frames (2) but every message.
    EXPECT_TRUE(stalledErrors.empty());
    ASSERT_FALSE(stalledProgress.empty());
    EXPECT_EQ(stalledProgress.back().message, "lhist preprocessing: done");
    EXPECT_LE(stalledFrames, 2);
    EXPECT_EQ(server.stop(), 0);
}

TEST(LhistSessionGLTest, AViewerCannotCancelAndLearnsOfTheOwnersCancel) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    std::string id;
    auto owner = openSmallPhantom(server, &id);
    id = test::shareToken(*owner);  // viewers join with a share token
    auto viewer = joinAsViewer(server, id);
    owner->send(orbit(30.0));
    // nc = 2048 on all 32^3 voxels: tens of seconds of clustering here.
    owner->send(lhist(4, 2048));
    const Observed first = watch(*viewer, SESSION_TIMEOUT, true);
    ASSERT_EQ(first.progress.size(), 1u);
    const std::uint32_t task = first.progress.front().taskId;
    ASSERT_LT(first.progress.front().fraction, 1.0);

    // A viewer's cancel_task is refused like its other inputs, and the task
    // runs on: more progress below 1 follows.
    viewer->send(p::CancelTask{0, task});
    auto refused = nextError(*viewer);
    ASSERT_TRUE(refused.has_value());
    EXPECT_EQ(refused->code, p::ErrorCode::BadState);
    const Observed stillRunning = watch(*viewer, SESSION_TIMEOUT, true);
    ASSERT_EQ(stillRunning.progress.size(), 1u);
    EXPECT_LT(stillRunning.progress.front().fraction, 1.0);

    // The owner cancels: it gets the error, the viewer a last progress that
    // says so (it cannot change the parameters the error asks to change).
    owner->send(p::CancelTask{0, task});
    auto cancelled = nextError(*owner);
    ASSERT_TRUE(cancelled.has_value());
    EXPECT_NE(cancelled->message.find("cancelled"), std::string::npos) << cancelled->message;
    std::vector<p::ErrorMessage> errors;
    int frames = 0;
    const auto rest = progressUntilEnd(*viewer, errors, frames);
    EXPECT_TRUE(errors.empty()) << errors.front().message;
    ASSERT_FALSE(rest.empty());
    EXPECT_EQ(rest.back().taskId, task);
    EXPECT_EQ(rest.back().fraction, 1.0);
    EXPECT_EQ(rest.back().message,
              "lhist preprocessing: cancelled; frames use the method's plain shading");
    EXPECT_EQ(cache.files(), 0);
    EXPECT_EQ(server.stop(), 0);
}

// The first task progress (task_id != 0), acknowledging frames; nullopt
// after an error or the timeout.
std::optional<p::Progress> firstProgress(Client& c) {
    const Observed seen = watch(c, SESSION_TIMEOUT, true);
    for (const p::ErrorMessage& e : seen.errors) ADD_FAILURE() << "error: " << e.message;
    if (seen.progress.empty()) return std::nullopt;
    return seen.progress.front();
}

// Acknowledges frames until one drawn for input `seq` or later (true), so
// that the server has rendered that state rather than a newer one
// replacing it (latest wins).
bool frameFor(Client& c, std::uint32_t seq) {
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = nextAckedFrame(c, 1s);
        if (frame && frame->header.inputSeq >= seq) return true;
    }
    return false;
}

// The value of a /metrics gauge, -1 when it is missing.
long long gauge(const std::string& metrics, const std::string& name) {
    const auto at = metrics.find("\n" + name + " ");
    if (at == std::string::npos) return -1;
    return std::stoll(metrics.substr(at + name.size() + 2));
}

// Background jobs running or queued, from one /metrics reply: two replies
// could see a job that moved from the queue to a worker in between in
// neither (CI saw 0 once).
long long jobsRunningOrQueued(const test::ServerProcess& server) {
    const auto reply = test::httpGet(server.port(), "/metrics");
    if (reply.status != 200) return -1;
    const long long running = gauge(reply.body, "obscura_background_jobs_running");
    const long long queued = gauge(reply.body, "obscura_background_jobs_queued");
    return running < 0 || queued < 0 ? -1 : running + queued;
}

// Until no background job runs or waits (true), or 20 s.
bool noJobsWithin20s(const test::ServerProcess& server) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < deadline) {
        if (jobsRunningOrQueued(server) == 0) return true;
        std::this_thread::sleep_for(100ms);
    }
    return false;
}

// A final frame after the task's end, with or without progress before it
// (a result already in memory comes without); false on an error.
bool resultArrives(Client& c, std::uint32_t notTask) {
    const Observed seen = watch(c, SESSION_TIMEOUT);
    EXPECT_TRUE(seen.errors.empty()) << seen.errors.front().message;
    if (!seen.errors.empty()) return false;
    for (const p::Progress& pr : seen.progress) EXPECT_NE(pr.taskId, notTask);
    if (seen.finalAfterDone) return true;
    int progress = 0;
    return seen.progress.empty() && finalFrameWithoutProgress(c, &progress);
}

TEST(LhistSessionGLTest, ACancelEndsOnlyThatSessionsWaitAndTheKeyStartsAgain) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    // nc = 256 on 32^3 voxels: seconds of work, cancelled within
    // milliseconds of its first progress.
    auto a = openSmallPhantom(server);
    a->send(orbit(30.0));
    a->send(lhist(4, 256));
    const auto first = firstProgress(*a);
    ASSERT_TRUE(first.has_value());
    ASSERT_LT(first->fraction, 1.0);
    a->send(p::CancelTask{0, first->taskId});
    auto cancelled = nextError(*a);
    ASSERT_TRUE(cancelled.has_value());
    EXPECT_NE(cancelled->message.find("cancelled"), std::string::npos) << cancelled->message;

    // Another session asks for the same key: a new job, not the cancelled
    // one's error (the old server answered every later request with it).
    auto b = openSmallPhantom(server);
    b->send(orbit(60.0));
    b->send(lhist(4, 256));
    const auto second = firstProgress(*b);
    ASSERT_TRUE(second.has_value()) << "no progress: the key stayed cancelled";
    EXPECT_NE(second->taskId, first->taskId);
    // B cancels too; A, having asked for something else, starts the key
    // once more and this time gets the result.
    b->send(p::CancelTask{0, second->taskId});
    ASSERT_TRUE(nextError(*b).has_value());
    p::SetMethod phong;
    phong.name = "phong";
    ASSERT_TRUE(frameFor(*a, a->send(phong)));
    a->send(lhist(4, 256));
    const auto third = firstProgress(*a);
    ASSERT_TRUE(third.has_value()) << "no progress: the key stayed cancelled for its session";
    EXPECT_NE(third->taskId, first->taskId);
    EXPECT_NE(third->taskId, second->taskId);
    EXPECT_TRUE(resultArrives(*a, second->taskId));
    EXPECT_EQ(cache.files(), 1);
    // B, once it asked for something else, gets the result from memory.
    ASSERT_TRUE(frameFor(*b, b->send(phong)));
    b->send(lhist(4, 256));
    int progress = 0;
    EXPECT_TRUE(finalFrameWithoutProgress(*b, &progress));
    EXPECT_EQ(progress, 0);
    EXPECT_EQ(server.stop(), 0);
}

TEST(LhistSessionGLTest, ASessionThatLeavesMidPreprocessingLeavesNoJobRunning) {
    CacheDir cache;
    test::ServerProcess server({"--lhist-cache", cache.path().string()});
    ASSERT_TRUE(server.ok());
    std::uint32_t task = 0;
    {
        auto c = openSmallPhantom(server);
        c->send(orbit(30.0));
        // nc = 2048 on all 32^3 voxels: tens of seconds of clustering here.
        c->send(lhist(4, 2048));
        const auto first = firstProgress(*c);
        ASSERT_TRUE(first.has_value());
        task = first->taskId;
        EXPECT_EQ(jobsRunningOrQueued(server), 1);
    }  // gone without bye
    EXPECT_TRUE(noJobsWithin20s(server)) << "the job outlived its only session";
    EXPECT_EQ(cache.files(), 0);
    // The same key later is a new job, not the old one still running.
    auto c = openSmallPhantom(server);
    c->send(orbit(30.0));
    c->send(lhist(4, 2048));
    const auto again = firstProgress(*c);
    ASSERT_TRUE(again.has_value());
    EXPECT_NE(again->taskId, task);
    EXPECT_EQ(server.stop(), 0);  // shutdown stops the running job, no hang
}

TEST(LhistSessionGLTest, AFullJobQueueRefusesWithTooLargeUntilThereIsRoom) {
    CacheDir cache;
    const auto configPath = cache.path() / "config.json";
    std::ofstream(configPath) << R"({"max_background_jobs": 1, "max_queued_jobs": 0})";
    test::ServerProcess server(
        {"--lhist-cache", cache.path().string(), "--config", configPath.string()});
    ASSERT_TRUE(server.ok());
    auto a = openSmallPhantom(server);
    a->send(orbit(30.0));
    a->send(lhist(4, 2048));
    const auto running = firstProgress(*a);
    ASSERT_TRUE(running.has_value());
    // The one worker is busy and nothing may wait: another key is refused,
    // once, and frames go on with the plain shading.
    auto b = openSmallPhantom(server);
    b->send(orbit(30.0));
    b->send(lhist(3, 2048));
    auto refused = nextError(*b);
    ASSERT_TRUE(refused.has_value());
    EXPECT_EQ(refused->code, p::ErrorCode::TooLarge);
    EXPECT_NE(refused->message.find("limit"), std::string::npos) << refused->message;
    b->send(orbit(40.0));
    EXPECT_TRUE(nextAckedFrame(*b).has_value());
    // The same key as the running job joins it instead.
    auto c = openSmallPhantom(server);
    c->send(orbit(30.0));
    c->send(lhist(4, 2048));
    const auto joined = firstProgress(*c);
    ASSERT_TRUE(joined.has_value());
    EXPECT_EQ(joined->taskId, running->taskId);
    // Once nobody waits for it, the worker is free: B's next frame starts
    // its job.
    a.reset();
    c.reset();
    ASSERT_TRUE(noJobsWithin20s(server));
    b->send(orbit(50.0));
    const auto started = firstProgress(*b);
    ASSERT_TRUE(started.has_value()) << "still refused after the worker became free";
    EXPECT_LT(started->fraction, 1.0);
    EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace obscura
