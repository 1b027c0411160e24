// Many users on one render thread (docs/server.md "Many users"): a light
// interactive client shares a real obscura-server with two heavy clients
// that keep reference-ao busy (refining, and turning their camera every
// 250 ms). Interactive frames come first and render time is shared by
// use, so the light client gets a frame after every heavy slice at worst,
// not after every round of all sessions. The test counts frames, it does not time them: while the
// light client completes its round trips, the heavy clients together may receive only about as many
// frames (round robin over three sessions gave them two per light frame).
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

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

class FairnessGLTest : public test::ServerFixture {};

std::unique_ptr<Client> heavyClient(const test::ServerProcess& server) {
    auto c = test::connectTo(server);
    EXPECT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:64"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, 384, 384});
    p::SetMethod method;
    method.name = "reference-ao";
    method.parameters = {{"samplesPerFrame", 4}, {"samples", 1 << 20}};
    c->send(method);
    c->send(test::orbit(30.0));
    return c;
}

// A heavy client: acknowledges every frame waiting and, every 250 ms, turns
// its camera, so its refinement starts again and never converges however
// fast this machine is (the server stops refining at 1024 samples).
struct Heavy {
    std::unique_ptr<Client> client;
    double azimuth = 30.0;
    std::chrono::steady_clock::time_point nextTurn = std::chrono::steady_clock::now();

    // The frames received since the last call.
    int serve() {
        int frames = 0;
        while (auto item = client->receive(0ms)) {
            if (auto* f = std::get_if<ReceivedFrame>(&*item)) {
                client->send(p::FrameAck{0, f->header.frameId});
                ++frames;
            }
        }
        const auto now = std::chrono::steady_clock::now();
        if (now >= nextTurn) {
            azimuth = std::fmod(azimuth + 7.0, 360.0);
            client->send(test::orbit(azimuth));
            nextTurn = now + 250ms;
        }
        return frames;
    }
};

TEST_F(FairnessGLTest, LightClientIsServedBetweenHeavySlices) {
    Heavy heavy1{heavyClient(*server)};
    Heavy heavy2{heavyClient(*server)};
    // Both are busy (refining, or drawing a turned camera) before we count.
    const auto warmup = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < warmup) {
        heavy1.serve();
        heavy2.serve();
        std::this_thread::sleep_for(5ms);
    }
    auto light = test::openSmallPhantom(*server);
    ASSERT_TRUE(test::nextAckedFrame(*light));
    heavy1.serve();
    heavy2.serve();

    constexpr int ROUND_TRIPS = 16;
    int heavyFrames = 0;
    for (int i = 0; i < ROUND_TRIPS; ++i) {
        const std::uint32_t seq = light->send(test::orbit(40.0 + i));
        bool answered = false;
        const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
        while (!answered && std::chrono::steady_clock::now() < deadline) {
            heavyFrames += heavy1.serve() + heavy2.serve();
            auto frame = test::nextAckedFrame(*light, 2ms);
            answered = frame && frame->header.inputSeq >= seq &&
                       (frame->header.flags & p::FRAME_INTERACTIVE);
        }
        ASSERT_TRUE(answered) << "round trip " << i << " got no interactive frame";
    }
    heavyFrames += heavy1.serve() + heavy2.serve();
    // A heavy frame is one slice; the light input waits for at most the one
    // in progress (and the heavy frames finished while its frame travels).
    EXPECT_LE(heavyFrames, ROUND_TRIPS * 3 / 2)
        << "the light client waited for the heavy sessions' refinement";
    // The heavy clients still make progress (a fast light client may have
    // finished its round trips between two heavy frames: wait for one).
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (heavyFrames == 0 && std::chrono::steady_clock::now() < deadline) {
        heavyFrames += heavy1.serve() + heavy2.serve();
        std::this_thread::sleep_for(5ms);
    }
    EXPECT_GT(heavyFrames, 0) << "the heavy clients made no progress";
}

// security.max_pixel_samples_per_s: a client that turns its camera after
// every frame gets no more than its cap allows, however fast the machine.
// demo:phantom:32 at 64x64 with interactive scale 0.5: 32x32 pixels of
// 32*sqrt(3)/2 ~ 27.7 samples (step 2 voxels) = 28378 pixel-samples a frame;
// at 100000 a second (plus the second's worth a session starts with) 2 s
// allow about 10 such frames. Uncapped, llvmpipe draws hundreds.
TEST(FairnessCapGLTest, PixelSampleCapHoldsASessionToItsRate) {
    test::TempConfig config(nlohmann::json{{"security", {{"max_pixel_samples_per_s", 100000}}}});
    test::ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    // The viewport first: the first frame is already a small one.
    auto c = test::connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::SetViewport{0, 64, 64});
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    ASSERT_TRUE(test::nextAckedFrame(*c));
    // The first frames (and the 64x64 final frame, 227000 pixel-samples)
    // spent the starting credit: count from an empty bucket.
    std::this_thread::sleep_for(2500ms);
    while (test::nextAckedFrame(*c, 200ms)) {
    }
    int frames = 0;
    double azimuth = 0.0;
    c->send(test::orbit(azimuth));
    const auto end = std::chrono::steady_clock::now() + 2s;
    while (std::chrono::steady_clock::now() < end) {
        auto frame = test::nextAckedFrame(*c, 50ms);
        if (!frame || !(frame->header.flags & p::FRAME_INTERACTIVE)) continue;
        ++frames;
        azimuth = std::fmod(azimuth + 2.0, 360.0);
        c->send(test::orbit(azimuth));
    }
    EXPECT_GE(frames, 2) << "the capped session made no progress";
    EXPECT_LE(frames, 14) << "the cap did not hold the session back";
    EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace obscura
