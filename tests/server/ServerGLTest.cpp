// Conformance tests against a real obscura-server on loopback, through the
// client library (PROTOCOL.md sections 3-5).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <unistd.h>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

#include "ServerFixture.h"
#include "ServerProcess.h"
#include "TempConfig.h"
#include "UploadTestSupport.h"
#include "obscura/client/Client.h"
#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;

constexpr auto TIMEOUT = 30s;

std::unique_ptr<Client> connectClient(const test::ServerProcess& server) {
    auto c = std::make_unique<Client>();
    auto connected = c->connect("127.0.0.1", server.port());
    EXPECT_TRUE(connected.ok()) << (connected.ok() ? "" : connected.error());
    return c;
}

// hello, open the small phantom, 64x64 viewport.
std::unique_ptr<Client> openPhantom(const test::ServerProcess& server) {
    auto c = connectClient(server);
    auto welcome = c->handshake();
    EXPECT_TRUE(welcome.ok());
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", TIMEOUT).has_value());
    c->send(p::SetViewport{0, 64, 64});
    return c;
}

p::SetCamera orbitCamera(double azimuth) {
    p::SetCamera camera;
    camera.pose = p::Orbit{azimuth, 20.0, 90.0, {0.0, 0.0, 0.0}};
    return camera;
}

std::optional<p::ErrorMessage> waitError(Client& c) {
    auto m = c.waitMessage("error", TIMEOUT);
    if (!m) return std::nullopt;
    return std::get<p::ErrorMessage>(*m);
}

bool nonBlank(const std::vector<std::uint8_t>& rgba) {
    int lit = 0;
    for (std::size_t i = 0; i + 3 < rgba.size(); i += 4)
        if (rgba[i] > 8 || rgba[i + 1] > 8 || rgba[i + 2] > 8) ++lit;
    return lit > static_cast<int>(rgba.size() / 4 / 50);
}

// Waits for a frame that reflects input `seq`, acking what arrives.
std::optional<ReceivedFrame> frameFor(Client& c, std::uint32_t seq) {
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = c.waitFrame(TIMEOUT);
        if (!frame) return std::nullopt;
        c.send(p::FrameAck{0, frame->header.frameId});
        if (frame->header.inputSeq >= seq) return frame;
    }
    return std::nullopt;
}

class ServerGLTest : public test::ServerFixture {};

TEST_F(ServerGLTest, HandshakeWelcomesWithCapabilities) {
    auto c = connectClient(*server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok()) << welcome.error().message;
    EXPECT_EQ(welcome->protocolVersion, static_cast<std::uint32_t>(p::PROTOCOL_VERSION));
    EXPECT_FALSE(welcome->sessionId.empty());
    ASSERT_TRUE(welcome->capabilities.methods.is_array());
    bool phong = false;
    for (const auto& m : welcome->capabilities.methods) phong |= m.at("name") == "phong";
    EXPECT_TRUE(phong);
    EXPECT_EQ(welcome->capabilities.limits.maxFramesInFlight, 2u);

    c->send(p::ListDatasets{});
    auto list = c->waitMessage("datasets", TIMEOUT);
    ASSERT_TRUE(list);
    const auto& datasets = std::get<p::Datasets>(*list).datasets;
    bool demo = false;
    for (const auto& d : datasets) demo |= d.id == "demo:phantom";
    EXPECT_TRUE(demo);
}

TEST_F(ServerGLTest, VersionMismatchIsRefused) {
    auto c = connectClient(*server);
    p::Hello hello;
    hello.protocolVersion = 99;
    hello.minProtocolVersion = 98;
    auto welcome = c->handshake(hello);
    ASSERT_FALSE(welcome.ok());
    EXPECT_EQ(welcome.error().code, p::ErrorCode::UnsupportedVersion);
}

TEST_F(ServerGLTest, MessageBeforeHelloIsBadState) {
    auto c = connectClient(*server);
    c->send(p::ListDatasets{});
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::BadState);
}

TEST_F(ServerGLTest, FrameReflectsCameraSeqAndDecodes) {
    auto c = openPhantom(*server);
    const std::uint32_t seq = c->send(orbitCamera(30.0));
    auto frame = frameFor(*c, seq);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.inputSeq, seq);
    EXPECT_EQ(frame->header.encoding, p::Encoding::Jpeg);
    auto image = client::decodeJpeg(frame->payload);
    ASSERT_TRUE(image.ok()) << image.error();
    EXPECT_EQ(static_cast<std::uint32_t>(image->width), frame->header.width);
    EXPECT_TRUE(nonBlank(image->rgba));
    // After the idle period a full-resolution final frame follows.
    std::optional<ReceivedFrame> final;
    while (auto next = c->waitFrame(5s)) {
        c->send(p::FrameAck{0, next->header.frameId});
        if (next->header.flags & p::FRAME_FINAL) {
            final = std::move(next);
            break;
        }
    }
    ASSERT_TRUE(final);
    EXPECT_EQ(final->header.width, 64u);
    EXPECT_EQ(final->header.inputSeq, seq);
}

TEST_F(ServerGLTest, MalformedJsonGivesErrorAndSessionWorks) {
    auto c = openPhantom(*server);
    c->sendText("{\"type\": \"set_camera\", \"seq\": ");
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::MalformedJson);
    const std::uint32_t seq = c->send(orbitCamera(10.0));
    EXPECT_TRUE(frameFor(*c, seq));
}

TEST_F(ServerGLTest, UnknownTypeGivesError) {
    auto c = openPhantom(*server);
    c->sendText("{\"type\": \"teleport\", \"seq\": 50}");
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::UnknownType);
    EXPECT_EQ(error->seq, 50u);
}

TEST_F(ServerGLTest, BadNumbersGiveErrorsAndSessionWorks) {
    auto c = openPhantom(*server);
    const std::uint32_t bad = c->nextSeq() + 10;
    c->sendText("{\"type\": \"set_viewport\", \"seq\": " + std::to_string(bad) +
                ", \"width\": 100000, \"height\": 64}");
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_TRUE(error->code == p::ErrorCode::OutOfRange || error->code == p::ErrorCode::TooLarge);
    EXPECT_EQ(error->field, "width");
    c->sendText("{\"type\": \"set_camera\", \"seq\": " + std::to_string(bad + 1) +
                ", \"eye\": [NaN, 0, 0]}");
    ASSERT_TRUE(waitError(*c));
    c->sendText("{\"type\": \"set_camera\", \"seq\": " + std::to_string(bad + 2) +
                ", \"eye\": [1e999, 0, 0]}");
    auto overflow = waitError(*c);
    ASSERT_TRUE(overflow);
    EXPECT_EQ(overflow->code, p::ErrorCode::OutOfRange);
    p::SetCamera camera = orbitCamera(45.0);
    camera.seq = bad + 3;
    const std::uint32_t seq = c->send(camera);
    auto frame = frameFor(*c, seq);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.inputSeq, seq);
}

TEST_F(ServerGLTest, BadMethodParameterIsRefused) {
    auto c = openPhantom(*server);
    p::SetMethod method;
    method.name = "phong";
    method.parameters = {{"shininess", -5.0}};
    c->send(method);
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::OutOfRange);
    EXPECT_EQ(error->field, "parameters.shininess");
    method.name = "no-such-method";
    method.parameters = nlohmann::json::object();
    c->send(method);
    auto missing = waitError(*c);
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->code, p::ErrorCode::NotFound);
}

TEST_F(ServerGLTest, BinaryGarbageClosesWithPolicyViolation) {
    auto c = openPhantom(*server);
    auto other = openPhantom(*server);
    c->sendBinary({0xde, 0xad, 0xbe, 0xef, 1, 2, 3});
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    while (!c->closed() && std::chrono::steady_clock::now() < deadline) (void)c->receive(100ms);
    ASSERT_TRUE(c->closed());
    EXPECT_EQ(c->closeCode(), 1008);
    const std::uint32_t seq = other->send(orbitCamera(5.0));
    EXPECT_TRUE(frameFor(*other, seq));
}

TEST_F(ServerGLTest, EightConcurrentClientsEachGetFrames) {
    std::vector<std::unique_ptr<Client>> clients;
    for (int i = 0; i < 8; ++i) clients.push_back(openPhantom(*server));
    std::vector<std::uint32_t> seqs;
    for (int i = 0; i < 8; ++i) seqs.push_back(clients[i]->send(orbitCamera(i * 40.0)));
    for (int i = 0; i < 8; ++i) {
        auto frame = frameFor(*clients[i], seqs[i]);
        ASSERT_TRUE(frame) << "client " << i;
        EXPECT_EQ(frame->header.inputSeq, seqs[i]);
    }
}

TEST_F(ServerGLTest, ClientVanishingMidFrameDoesNotHurtOthers) {
    auto survivor = openPhantom(*server);
    {
        auto leaver = openPhantom(*server);
        for (int i = 0; i < 5; ++i) leaver->send(orbitCamera(i * 10.0));
        // Destroyed without reading: its frames are in flight.
    }
    {
        auto c = openPhantom(*server);
        c->send(orbitCamera(1.0));
    }
    const std::uint32_t seq = survivor->send(orbitCamera(77.0));
    auto frame = frameFor(*survivor, seq);
    ASSERT_TRUE(frame);
    EXPECT_TRUE(server->running());
}

TEST_F(ServerGLTest, SlowReaderGetsAtMostWindowFrames) {
    auto c = openPhantom(*server);
    std::uint32_t last = 0;
    for (int i = 0; i < 20; ++i) {
        last = c->send(orbitCamera(i * 3.0));
        std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(1500ms);
    std::vector<ReceivedFrame> frames;
    while (auto f = c->waitFrame(300ms)) frames.push_back(std::move(*f));
    EXPECT_GE(frames.size(), 1u);
    EXPECT_LE(frames.size(), 2u);
    // Acking opens the window: the latest state arrives, nothing stale after.
    c->send(p::FrameAck{0, frames.back().header.frameId});
    auto latest = frameFor(*c, last);
    ASSERT_TRUE(latest);
    EXPECT_EQ(latest->header.inputSeq, last);
}

TEST_F(ServerGLTest, ScreenshotPngChecksumMatchesPixels) {
    auto c = openPhantom(*server);
    c->send(orbitCamera(20.0));
    const std::uint32_t seq = c->send(p::Screenshot{});
    std::optional<ReceivedFrame> shot;
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    while (!shot && std::chrono::steady_clock::now() < deadline) {
        auto f = c->waitFrame(TIMEOUT);
        ASSERT_TRUE(f);
        c->send(p::FrameAck{0, f->header.frameId});
        if (f->header.flags & p::FRAME_SCREENSHOT) shot = std::move(f);
    }
    ASSERT_TRUE(shot);
    EXPECT_EQ(shot->header.encoding, p::Encoding::Png);
    EXPECT_GE(shot->header.inputSeq, seq);
    ASSERT_TRUE(shot->header.flags & p::FRAME_CHECKSUM);
    const auto path = std::filesystem::temp_directory_path() /
                      ("obscura-shot-" + std::to_string(::getpid()) + ".png");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(shot->payload.data()),
               static_cast<std::streamsize>(shot->payload.size()));
    auto in = OIIO::ImageInput::open(path.string());
    ASSERT_TRUE(in);
    const auto& spec = in->spec();
    ASSERT_EQ(spec.nchannels, 4);
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(spec.width) * spec.height * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, rgba.data()));
    in->close();
    std::filesystem::remove(path);
    EXPECT_EQ(static_cast<std::uint32_t>(spec.width), shot->header.width);
    EXPECT_TRUE(p::checksumMatches(shot->header, rgba));
    EXPECT_TRUE(nonBlank(rgba));
}

// Two screenshots of one state must be the same pixels: final frames use a
// fixed jitter pattern (interactive ones vary), so a client can compare them.
TEST_F(ServerGLTest, ScreenshotsOfOneStateAreBitIdentical) {
    auto c = openPhantom(*server);
    c->send(orbitCamera(35.0));
    std::vector<std::uint32_t> checksums;
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    for (int shot = 0; shot < 2; ++shot) {
        c->send(p::Screenshot{});
        bool got = false;
        while (!got && std::chrono::steady_clock::now() < deadline) {
            auto f = c->waitFrame(TIMEOUT);
            ASSERT_TRUE(f);
            c->send(p::FrameAck{0, f->header.frameId});
            if (f->header.flags & p::FRAME_SCREENSHOT) {
                ASSERT_TRUE(f->header.flags & p::FRAME_CHECKSUM);
                checksums.push_back(f->header.checksum);
                got = true;
            }
        }
        ASSERT_TRUE(got);
    }
    EXPECT_EQ(checksums[0], checksums[1]);
}

// Interactive frames vary their jitter input by input, seeded by a count of
// the session's states, not of frames rendered nor of message seqs. Two
// sessions send the same cameras: one all at once (the server draws the
// newest, a few frames in all), one waiting for each frame and once for the
// final frame (a frame each, and the final frame's passes acked, every ack a
// seq). Their last frames are the same pixels. With a count of frames the
// native client's h264-against-raw test fell from 37 to 30 dB PSNR whenever
// a loaded server drew the raw session's frames differently.
TEST_F(ServerGLTest, AnInteractiveFrameIsTheSamePixelsWhateverFramesCameBefore) {
    constexpr int CAMERAS = 12;
    p::SetQuality raw;
    raw.encoding = p::Encoding::Raw;
    raw.interactiveScale = 1.0;
    auto render = [&](bool waitForEachFrame) -> std::optional<ReceivedFrame> {
        auto c = openPhantom(*server);
        c->send(raw);
        std::uint32_t seq = 0;
        for (int i = 0; i < CAMERAS; ++i) {
            seq = c->send(orbitCamera(10.0 + 5.0 * i));
            for (bool done = !waitForEachFrame || i + 1 == CAMERAS; !done;) {
                auto f = frameFor(*c, seq);
                if (!f) return std::nullopt;
                done = i != 0 || (f->header.flags & p::FRAME_FINAL);
            }
        }
        return frameFor(*c, seq);
    };
    auto atOnce = render(false);
    auto oneByOne = render(true);
    ASSERT_TRUE(atOnce && oneByOne);
    EXPECT_FALSE(atOnce->header.flags & p::FRAME_FINAL) << "an interactive frame";
    EXPECT_FALSE(oneByOne->header.flags & p::FRAME_FINAL) << "an interactive frame";
    EXPECT_TRUE(nonBlank(atOnce->payload));
    EXPECT_TRUE(atOnce->payload == oneByOne->payload);
}

// Interactive frames interleave four ray starts over each 2x2 block and are
// resolved before they are encoded (RenderSettings::interleavedJitter): the
// frame a user sees while moving is near the still of the same camera, not
// a white-noise sample of it. demo:chest-ct, phong, 160^2: one start per
// pixel (a per-pixel hash) measured RMSE 0.072 against the still, the
// resolved interleaved frame 0.042 (the rest is its step, twice the still's).
TEST_F(ServerGLTest, AnInteractiveFrameIsNearTheStillOfItsCamera) {
    auto c = connectClient(*server);
    ASSERT_TRUE(c->handshake().ok());
    p::SetQuality raw;
    raw.encoding = p::Encoding::Raw;
    raw.interactiveScale = 1.0;
    c->send(raw);
    c->send(p::SetViewport{0, 160, 160});
    c->send(p::OpenDataset{0, "demo:chest-ct"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", TIMEOUT).has_value());
    const std::uint32_t seq = c->send(orbitCamera(30.0));
    std::optional<ReceivedFrame> interactive, still;
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    while (!still && std::chrono::steady_clock::now() < deadline) {
        auto f = frameFor(*c, seq);
        ASSERT_TRUE(f);
        if (f->header.flags & p::FRAME_FINAL)
            still = std::move(f);
        else if (!interactive && (f->header.flags & p::FRAME_INTERACTIVE))
            interactive = std::move(f);
    }
    ASSERT_TRUE(interactive && still);
    ASSERT_EQ(interactive->payload.size(), still->payload.size());
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i + 3 < still->payload.size(); i += 4)
        for (std::size_t k = 0; k < 3; ++k, ++count) {
            const double d = (interactive->payload[i + k] - still->payload[i + k]) / 255.0;
            sum += d * d;
        }
    const double rmse = std::sqrt(sum / static_cast<double>(count));
    RecordProperty("rmse", std::to_string(rmse));
    EXPECT_TRUE(nonBlank(still->payload));
    EXPECT_LT(rmse, 0.055) << "the interactive frame against the still";
}

TEST_F(ServerGLTest, StillInRawEncodingCarriesChecksum) {
    auto c = openPhantom(*server);
    p::SetQuality quality;
    quality.encoding = p::Encoding::Raw;
    c->send(quality);
    const std::uint32_t seq = c->send(p::RequestStill{});
    auto frame = frameFor(*c, seq);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.encoding, p::Encoding::Raw);
    EXPECT_TRUE(p::checksumMatches(frame->header, frame->payload));
}

TEST_F(ServerGLTest, HealthMetricsAndStaticFiles) {
    {
        auto c = openPhantom(*server);
        const std::uint32_t seq = c->send(orbitCamera(0.0));
        ASSERT_TRUE(frameFor(*c, seq));
        c->send(p::GetStats{});
        auto stats = c->waitMessage("stats", TIMEOUT);
        ASSERT_TRUE(stats);
        const auto& s = std::get<p::Stats>(*stats);
        EXPECT_GE(s.framesRendered, 1u);
        // The structure cache by kind, as /metrics has it (docs/large-volumes.md).
        ASSERT_TRUE(s.structures) << "no stats.structures";
        EXPECT_GT(s.structures->budgetBytes, 0u);
        std::uint64_t sum = 0;
        bool scalar = false;
        for (const p::StructureKindBytes& k : s.structures->kinds) {
            sum += k.residentBytes;
            scalar = scalar || (k.kind == "scalar" && k.residentBytes > 0);
        }
        EXPECT_TRUE(scalar) << "the volume texture is resident";
        EXPECT_EQ(sum, s.structures->residentBytes);
        EXPECT_LE(s.structures->residentBytes, s.structures->budgetBytes);
        EXPECT_GE(s.structures->misses, 1u) << "the frame built its structures";
    }
    auto health = test::httpGet(server->port(), "/health");
    EXPECT_EQ(health.status, 200);
    const auto json = nlohmann::json::parse(health.body);
    EXPECT_EQ(json.at("ok"), true);
    EXPECT_FALSE(json.at("gpu").get<std::string>().empty());
    auto metrics = test::httpGet(server->port(), "/metrics");
    EXPECT_EQ(metrics.status, 200);
    EXPECT_NE(metrics.body.find("obscura_frames_sent_total"), std::string::npos);
    EXPECT_NE(metrics.body.find("obscura_render_ms_count"), std::string::npos);
    EXPECT_NE(metrics.body.find("obscura_gpu_structure_bytes"), std::string::npos);
    // The frame's structures, by kind (docs/large-volumes.md).
    EXPECT_NE(metrics.body.find("obscura_gpu_resident_bytes{kind=\"scalar\"} "), std::string::npos);
    EXPECT_NE(metrics.body.find("obscura_gpu_memory_budget_bytes "), std::string::npos);
    auto index = test::httpGet(server->port(), "/");
    EXPECT_EQ(index.status, 200);
    EXPECT_NE(index.contentType.find("text/html"), std::string::npos);
    EXPECT_EQ(test::httpGet(server->port(), "/../../etc/passwd").status, 404);
    EXPECT_EQ(test::httpGet(server->port(), "/%2e%2e/etc/passwd").status, 404);
}

// --- Servers started with their own configuration ------------------------

// A JSON config file that lives as long as the object.
using test::sha256Of;
using test::TempConfig;
using test::tinyNrrd;

// Reads until the server closes the connection (or the timeout).
bool waitClosed(Client& c, std::chrono::milliseconds timeout = TIMEOUT) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!c.closed() && std::chrono::steady_clock::now() < deadline) (void)c.receive(50ms);
    return c.closed();
}

// Reads messages until a `bye` (skipping frames); returns its reason.
std::optional<std::string> waitBye(Client& c, std::chrono::milliseconds timeout = TIMEOUT) {
    auto m = c.waitMessage("bye", timeout);
    if (!m) return std::nullopt;
    return std::get<p::ServerBye>(*m).reason;
}

TEST(ServerConfigGLTest, GracefulShutdownClosesSessionsWithReason) {
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto a = openPhantom(server);
    auto b = openPhantom(server);
    ASSERT_TRUE(frameFor(*a, a->send(orbitCamera(10.0))));
    // b has frames in flight and never acks them.
    for (int i = 0; i < 3; ++i) b->send(orbitCamera(i * 20.0));
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(server.stop(), 0) << "exit status after SIGTERM";
    EXPECT_LT(std::chrono::steady_clock::now() - start, 5s) << "shutdown must be prompt";
    for (Client* c : {a.get(), b.get()}) {
        EXPECT_EQ(waitBye(*c, 5s), "shutdown");
        ASSERT_TRUE(waitClosed(*c, 5s));
        EXPECT_EQ(c->closeCode(), 1001);  // going away
        EXPECT_EQ(c->closeReason(), "shutdown");
    }
}

TEST(ServerConfigGLTest, ShutdownRightAfterStartExitsCleanly) {
    // SIGTERM as soon as the port is known: the handler is already installed.
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, MaxFramesInFlightFromConfigReachesRenderThread) {
    TempConfig config(nlohmann::json{{"limits", {{"max_frames_in_flight", 1}}}});
    test::ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_EQ(welcome->capabilities.limits.maxFramesInFlight, 1u);
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", TIMEOUT));
    c->send(p::SetViewport{0, 64, 64});
    std::uint32_t last = 0;
    for (int i = 0; i < 10; ++i) {
        last = c->send(orbitCamera(i * 5.0));
        std::this_thread::sleep_for(20ms);
    }
    std::this_thread::sleep_for(1500ms);
    std::vector<ReceivedFrame> frames;
    while (auto f = c->waitFrame(300ms)) frames.push_back(std::move(*f));
    ASSERT_EQ(frames.size(), 1u) << "a window of 1 frame";
    c->send(p::FrameAck{0, frames.back().header.frameId});
    auto latest = frameFor(*c, last);
    ASSERT_TRUE(latest);
    EXPECT_EQ(latest->header.inputSeq, last);
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, ListDatasetsGivesRealDimsOfUnopenedFiles) {
    // A few of the shared volumes, linked into a directory of their own so
    // the test loads only small files.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("obscura-test-data-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::filesystem::path data = OBSCURA_DATA_DIR;
    for (const char* name : {"bucky_32x32x32_uint8.raw", "headsq_64x64x93_int16.raw.gz"})
        std::filesystem::create_symlink(data / name, dir / name);
    // A header's data file must stay inside --data once links are followed
    // (docs/security.md): this pair is copied, not linked out of the root.
    for (const char* name : {"HeadMRVolume.mhd", "HeadMRVolume.raw"})
        std::filesystem::copy_file(data / name, dir / name);
    test::ServerProcess server({"--data", dir.string()});
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::ListDatasets{});
    auto list = c->waitMessage("datasets", TIMEOUT);
    ASSERT_TRUE(list);
    std::map<std::string, p::DatasetInfo> byId;
    for (const auto& d : std::get<p::Datasets>(*list).datasets) byId[d.id] = d;
    ASSERT_EQ(byId.count("bucky_32x32x32_uint8.raw"), 1u);
    EXPECT_EQ(byId["bucky_32x32x32_uint8.raw"].dims, (std::array<std::uint32_t, 3>{32, 32, 32}));
    EXPECT_EQ(byId["bucky_32x32x32_uint8.raw"].voxelType, "uint8");
    ASSERT_EQ(byId.count("headsq_64x64x93_int16.raw.gz"), 1u);
    EXPECT_EQ(byId["headsq_64x64x93_int16.raw.gz"].dims,
              (std::array<std::uint32_t, 3>{64, 64, 93}));
    EXPECT_EQ(byId["headsq_64x64x93_int16.raw.gz"].voxelType, "int16");
    ASSERT_EQ(byId.count("HeadMRVolume.mhd"), 1u);
    EXPECT_EQ(byId["HeadMRVolume.mhd"].dims, (std::array<std::uint32_t, 3>{48, 62, 42}));
    EXPECT_EQ(byId["HeadMRVolume.mhd"].spacing, (p::Vec3{4.0, 4.0, 4.0}));
    // The header's voxel file is not a dataset of its own.
    EXPECT_EQ(byId.count("HeadMRVolume.raw"), 0u);
    ASSERT_EQ(byId.count("demo:phantom"), 1u);
    EXPECT_GT(byId["demo:phantom"].dims[0], 1u);
    ASSERT_EQ(byId.count("demo:cornell-hard"), 1u);
    EXPECT_EQ(byId["demo:cornell-hard"].dims, (std::array<std::uint32_t, 3>{128, 128, 128}));
    for (const auto& [id, d] : byId) {
        EXPECT_NE(d.voxelType, "unreadable") << id;
        EXPECT_FALSE(d.histogram.has_value()) << id << ": lists leave histograms out";
    }
    c.reset();
    EXPECT_EQ(server.stop(), 0);
    std::filesystem::remove_all(dir);
}

TEST(ServerConfigGLTest, DatasetOpenedCarriesHistogram) {
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    auto opened = c->waitMessage("dataset_opened", TIMEOUT);
    ASSERT_TRUE(opened);
    const p::DatasetInfo& d = std::get<p::DatasetOpened>(*opened).dataset;
    ASSERT_TRUE(d.histogram.has_value());
    EXPECT_EQ(d.histogram->bins.size(), 256u);
    std::uint64_t total = 0;
    for (auto n : d.histogram->bins) total += n;
    EXPECT_EQ(total, std::uint64_t{d.dims[0]} * d.dims[1] * d.dims[2]);
    ASSERT_TRUE(d.valueRange.has_value());
    EXPECT_EQ(d.histogram->valueRange, *d.valueRange);
    // A phantom has structure: more than one bin is populated.
    int populated = 0;
    for (auto n : d.histogram->bins) populated += n > 0;
    EXPECT_GT(populated, 1);
    c.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, AuthTokenRequiredAndChecked) {
    test::ServerProcess server({"--auth-token", "s3cret-token"});
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_TRUE(welcome->authRequired);
    // Anything but auth is refused until auth_ok.
    c->send(p::ListDatasets{});
    auto refused = waitError(*c);
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->code, p::ErrorCode::Unauthorized);
    c->send(p::Auth{0, "wrong-token"});
    auto bad = waitError(*c);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->code, p::ErrorCode::Unauthorized);
    EXPECT_FALSE(c->closed());
    const std::uint32_t seq = c->send(p::Auth{0, "s3cret-token"});
    auto ok = c->waitMessage("auth_ok", TIMEOUT);
    ASSERT_TRUE(ok);
    EXPECT_EQ(std::get<p::AuthOk>(*ok).seq, seq);
    c->send(p::ListDatasets{});
    EXPECT_TRUE(c->waitMessage("datasets", TIMEOUT));
    // Three refused tokens end the connection.
    auto d = connectClient(server);
    ASSERT_TRUE(d->handshake().ok());
    for (int i = 0; i < 3; ++i) d->send(p::Auth{0, "guess-" + std::to_string(i)});
    ASSERT_TRUE(waitClosed(*d));
    EXPECT_EQ(d->closeCode(), 1008);
    c.reset();
    d.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, AuthTokenFromEnvironmentAndNoTokenMeansNoAuth) {
    ::setenv("OBSCURA_AUTH_TOKEN", "env-token", 1);
    test::ServerProcess server;
    ::unsetenv("OBSCURA_AUTH_TOKEN");
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_TRUE(welcome->authRequired);
    c->send(p::Auth{0, "env-token"});
    EXPECT_TRUE(c->waitMessage("auth_ok", TIMEOUT));
    c.reset();
    EXPECT_EQ(server.stop(), 0);
    test::ServerProcess open;
    ASSERT_TRUE(open.ok());
    auto o = connectClient(open);
    auto plain = o->handshake();
    ASSERT_TRUE(plain.ok());
    EXPECT_FALSE(plain->authRequired);
    o->send(p::ListDatasets{});
    EXPECT_TRUE(o->waitMessage("datasets", TIMEOUT));
    o.reset();
    EXPECT_EQ(open.stop(), 0);
}

TEST(ServerConfigGLTest, IdleSessionIsClosedWithIdleTimeout) {
    test::ServerProcess server({"--idle-timeout", "1"});
    ASSERT_TRUE(server.ok());
    auto idle = connectClient(server);
    auto welcome = idle->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_EQ(welcome->capabilities.limits.idleTimeoutSeconds, 1u);
    auto busy = connectClient(server);
    ASSERT_TRUE(busy->handshake().ok());
    const auto start = std::chrono::steady_clock::now();
    // busy keeps sending input twice a second: it stays.
    std::optional<std::string> reason;
    while (!reason && std::chrono::steady_clock::now() - start < 10s) {
        busy->send(p::GetStats{});
        reason = waitBye(*idle, 400ms);
    }
    EXPECT_EQ(reason, "idle_timeout");
    EXPECT_GE(std::chrono::steady_clock::now() - start, 900ms);
    ASSERT_TRUE(waitClosed(*idle, 5s));
    EXPECT_EQ(idle->closeCode(), 1000);
    EXPECT_EQ(idle->closeReason(), "idle_timeout");
    EXPECT_FALSE(busy->closed());
    busy->send(p::GetStats{});
    EXPECT_TRUE(busy->waitMessage("stats", TIMEOUT));
    idle.reset();
    busy.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, ConnectionBeyondMaxSessionsIsRefused) {
    TempConfig config(nlohmann::json{{"limits", {{"max_sessions", 2}}}});
    test::ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    auto a = connectClient(server);
    ASSERT_TRUE(a->handshake().ok());
    auto b = connectClient(server);
    ASSERT_TRUE(b->handshake().ok());
    auto c = connectClient(server);
    auto refused = c->handshake();
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, p::ErrorCode::TooLarge);
    EXPECT_NE(refused.error().message.find("max_sessions"), std::string::npos);
    ASSERT_TRUE(waitClosed(*c));
    EXPECT_EQ(c->closeCode(), 1013);  // try again later
    // A slot frees when a session ends.
    a.reset();
    c.reset();
    std::this_thread::sleep_for(300ms);
    auto d = connectClient(server);
    EXPECT_TRUE(d->handshake().ok());
    b.reset();
    d.reset();
    EXPECT_EQ(server.stop(), 0);
}

// Sends a whole file: the first chunk as JSON (base64), the rest as OBSU
// binary chunks. Seqs are explicit because binary chunks bypass
// Client::send's numbering.

using test::Uploader;

TEST(ServerConfigGLTest, UploadedVolumeIsListedOpenedAndRendered) {
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_NE(std::find(welcome->capabilities.features.begin(),
                        welcome->capabilities.features.end(), "upload"),
              welcome->capabilities.features.end());
    const auto file = tinyNrrd();
    Uploader up(*c);
    const std::uint32_t beginSeq =
        up.sendJson(p::UploadBegin{0, "tiny-ball", "tiny.nrrd", file.size(), sha256Of(file)});
    auto accepted = c->waitMessage("upload_accepted", TIMEOUT);
    ASSERT_TRUE(accepted);
    const auto& a = std::get<p::UploadAccepted>(*accepted);
    EXPECT_EQ(a.seq, beginSeq);
    EXPECT_GE(a.maxChunkBytes, 1000u);
    up.sendFile(a.uploadId, file, 1000);
    const std::uint32_t endSeq = up.sendJson(p::UploadEnd{0, a.uploadId});
    bool verifying = false;
    std::optional<p::UploadComplete> complete;
    const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
    while (!complete && std::chrono::steady_clock::now() < deadline) {
        auto in = c->receive(200ms);
        if (!in) continue;
        auto* m = std::get_if<p::ServerMessage>(&*in);
        ASSERT_TRUE(m);
        if (auto* e = std::get_if<p::ErrorMessage>(m)) FAIL() << e->message;
        if (auto* pr = std::get_if<p::Progress>(m)) verifying |= pr->message == "verifying";
        if (auto* done = std::get_if<p::UploadComplete>(m)) complete = *done;
    }
    ASSERT_TRUE(complete);
    EXPECT_TRUE(verifying);
    EXPECT_EQ(complete->seq, endSeq);
    EXPECT_EQ(complete->dataset.id, "upload:tiny-ball");
    EXPECT_EQ(complete->dataset.dims, (std::array<std::uint32_t, 3>{16, 16, 16}));
    ASSERT_TRUE(complete->dataset.histogram.has_value());
    c->send(p::ListDatasets{up.seq++});
    auto list = c->waitMessage("datasets", TIMEOUT);
    ASSERT_TRUE(list);
    bool listed = false;
    for (const auto& d : std::get<p::Datasets>(*list).datasets)
        listed |= d.id == "upload:tiny-ball";
    EXPECT_TRUE(listed);
    // The uploading session opens it and gets a frame (uploads are private
    // to their session: HardeningGLTest checks that others cannot).
    auto& viewer = c;
    viewer->send(p::OpenDataset{0, "upload:tiny-ball"});
    ASSERT_TRUE(viewer->waitMessage("dataset_opened", TIMEOUT));
    viewer->send(p::SetViewport{0, 64, 64});
    p::SetCamera camera;
    camera.pose = p::Orbit{30.0, 20.0, 40.0, {0.0, 0.0, 0.0}};
    const std::uint32_t seq = viewer->send(camera);
    auto frame = frameFor(*viewer, seq);
    ASSERT_TRUE(frame);
    auto image = client::decodeJpeg(frame->payload);
    ASSERT_TRUE(image.ok());
    EXPECT_TRUE(nonBlank(image->rgba));
    // The same name again is refused.
    c->send(p::UploadBegin{0, "tiny-ball", "tiny.nrrd", file.size(), sha256Of(file)});
    auto dup = waitError(*c);
    ASSERT_TRUE(dup);
    EXPECT_EQ(dup->code, p::ErrorCode::BadValue);
    EXPECT_EQ(dup->field, "name");
    c.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, UploadWithWrongSha256IsRefused) {
    test::ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    ASSERT_TRUE(c->handshake().ok());
    const auto file = tinyNrrd();
    std::vector<std::uint8_t> other = file;
    other.back() ^= 1;
    Uploader up(*c);
    up.sendJson(p::UploadBegin{0, "bad-sum", "bad.nrrd", file.size(), sha256Of(other)});
    auto accepted = c->waitMessage("upload_accepted", TIMEOUT);
    ASSERT_TRUE(accepted);
    const auto id = std::get<p::UploadAccepted>(*accepted).uploadId;
    up.sendFile(id, file, 2000);
    const std::uint32_t endSeq = up.sendJson(p::UploadEnd{0, id});
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::BadValue);
    EXPECT_EQ(error->field, "sha256");
    EXPECT_EQ(error->seq, endSeq);
    // Not in the catalog, and a chunk out of order is refused too.
    c->send(p::ListDatasets{up.seq++});
    auto list = c->waitMessage("datasets", TIMEOUT);
    ASSERT_TRUE(list);
    for (const auto& d : std::get<p::Datasets>(*list).datasets) EXPECT_NE(d.id, "upload:bad-sum");
    up.sendJson(p::UploadBegin{0, "gap", "gap.nrrd", file.size(), sha256Of(file)});
    accepted = c->waitMessage("upload_accepted", TIMEOUT);
    ASSERT_TRUE(accepted);
    p::UploadChunk gap;
    gap.uploadId = std::get<p::UploadAccepted>(*accepted).uploadId;
    gap.offset = 100;
    gap.data = {1, 2, 3};
    up.sendJson(gap);
    auto gapError = waitError(*c);
    ASSERT_TRUE(gapError);
    EXPECT_EQ(gapError->code, p::ErrorCode::BadValue);
    EXPECT_EQ(gapError->field, "offset");
    c.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(ServerConfigGLTest, OversizedUploadIsTooLarge) {
    TempConfig config(nlohmann::json{{"max_upload_bytes", 1000}});
    test::ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    auto c = connectClient(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    EXPECT_EQ(welcome->capabilities.limits.maxUploadBytes, 1000u);
    const auto file = tinyNrrd();  // 4 KiB and more
    c->send(p::UploadBegin{0, "big", "big.nrrd", file.size(), sha256Of(file)});
    auto error = waitError(*c);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::TooLarge);
    EXPECT_EQ(error->field, "total_size");
    c.reset();
    EXPECT_EQ(server.stop(), 0);
}

// --- TLS (https / wss) ----------------------------------------------------

// A self-signed certificate for 127.0.0.1, made by the openssl CLI.
struct SelfSignedCert {
    std::filesystem::path dir;
    std::filesystem::path cert;
    std::filesystem::path key;
    bool ok = false;
    SelfSignedCert() {
        dir = std::filesystem::temp_directory_path() /
              ("obscura-test-tls-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir);
        cert = dir / "cert.pem";
        key = dir / "key.pem";
        const std::string command =
            "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
            "-subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 -keyout " +
            key.string() + " -out " + cert.string() + " >/dev/null 2>&1";
        ok = std::system(command.c_str()) == 0;
    }
    ~SelfSignedCert() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

namespace tls {
namespace asio = boost::asio;
namespace beast = boost::beast;
using Stream = beast::ssl_stream<beast::tcp_stream>;

// A client context that trusts exactly `cert`.
asio::ssl::context clientContext(const std::filesystem::path& cert) {
    asio::ssl::context context(asio::ssl::context::tls_client);
    context.load_verify_file(cert.string());
    context.set_verify_mode(asio::ssl::verify_peer);
    return context;
}

void connect(Stream& stream, asio::io_context& io, std::uint16_t port) {
    asio::ip::tcp::resolver resolver(io);
    beast::get_lowest_layer(stream).expires_after(10s);
    beast::get_lowest_layer(stream).connect(resolver.resolve("127.0.0.1", std::to_string(port)));
    stream.handshake(asio::ssl::stream_base::client);
}

}  // namespace tls

TEST(ServerConfigGLTest, TlsServesHttpsAndWssWithFrames) {
    SelfSignedCert cert;
    ASSERT_TRUE(cert.ok) << "openssl req failed";
    test::ServerProcess server({"--tls-cert", cert.cert.string(), "--tls-key", cert.key.string()});
    ASSERT_TRUE(server.ok());
    namespace beast = boost::beast;
    namespace http = beast::http;
    namespace websocket = beast::websocket;
    boost::asio::io_context io;
    auto context = tls::clientContext(cert.cert);
    {
        // https GET /health, the certificate verified against the one made above.
        tls::Stream stream(io, context);
        tls::connect(stream, io, server.port());
        http::request<http::empty_body> req{http::verb::get, "/health", 11};
        req.set(http::field::host, "127.0.0.1");
        http::write(stream, req);
        beast::flat_buffer buffer;
        http::response<http::string_body> res;
        http::read(stream, buffer, res);
        EXPECT_EQ(res.result_int(), 200u);
        EXPECT_EQ(nlohmann::json::parse(res.body()).at("ok"), true);
    }
    // Plain WebSocket on the TLS port gets no session; the server stays up.
    {
        Client plain;
        auto connected = plain.connect("127.0.0.1", server.port());
        EXPECT_FALSE(connected.ok() && plain.handshake({}, 2s).ok());
    }
    EXPECT_TRUE(server.running());
    // wss: handshake, open a dataset and receive a frame.
    websocket::stream<tls::Stream> ws(io, context);
    tls::connect(ws.next_layer(), io, server.port());
    beast::get_lowest_layer(ws).expires_never();
    ws.handshake("127.0.0.1", "/");
    auto sendJson = [&](const p::ClientMessage& m) {
        ws.text(true);
        ws.write(boost::asio::buffer(p::encodeClientMessage(m)));
    };
    p::Hello hello;
    hello.seq = 1;
    sendJson(hello);
    beast::flat_buffer buffer;
    ws.read(buffer);
    ASSERT_TRUE(ws.got_text());
    auto welcome = p::decodeServerMessage(beast::buffers_to_string(buffer.data()));
    ASSERT_TRUE(welcome.ok());
    EXPECT_TRUE(std::holds_alternative<p::Welcome>(welcome->message));
    buffer.consume(buffer.size());
    sendJson(p::OpenDataset{2, "demo:phantom:32"});
    sendJson(p::SetViewport{3, 64, 64});
    p::SetCamera camera = orbitCamera(15.0);
    camera.seq = 4;
    sendJson(camera);
    // Frames of earlier inputs may come first: ack them and wait for seq 4.
    std::optional<p::FrameHeader> header;
    std::uint32_t seq = 5;
    for (int i = 0; i < 40 && !(header && header->inputSeq >= 4); ++i) {
        ws.read(buffer);
        if (!ws.got_text()) {
            const auto data = buffer.data();
            auto frame =
                p::decodeFrame({static_cast<const std::uint8_t*>(data.data()), data.size()});
            ASSERT_TRUE(frame.ok());
            header = frame->header;
            sendJson(p::FrameAck{seq++, header->frameId});
        }
        buffer.consume(buffer.size());
    }
    ASSERT_TRUE(header);
    EXPECT_EQ(header->inputSeq, 4u);
    EXPECT_GT(header->width, 0u);
    ws.close(websocket::close_code::normal);
    EXPECT_EQ(server.stop(), 0);
}

}  // namespace
}  // namespace obscura
