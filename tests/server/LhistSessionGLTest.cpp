// The lhist method's background preprocessing against a real obscura-server
// (PROTOCOL.md `progress`, `cancel_task`): progress with a task id and a
// rising fraction, then a fresh final frame; a second session and a
// restarted server reuse the result (memory, then disk cache); cancel_task
// stops the task with an error, and the session carries on.
#include <chrono>
#include <filesystem>
#include <string>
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
    // The job runs on and lands in the cache; a new session gets it.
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

}  // namespace
}  // namespace obscura
