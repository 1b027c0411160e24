// Conformance tests against a real obscura-server on loopback, through the
// client library (PROTOCOL.md sections 3-5).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "ServerProcess.h"
#include "obscura/client/Client.h"
#include "obscura/protocol/Crc32.h"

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

class ServerGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        server = std::make_unique<test::ServerProcess>();
        ASSERT_TRUE(server->ok()) << "obscura-server did not start";
    }
    void TearDown() override {
        if (server) {
            EXPECT_EQ(server->stop(), 0) << "server did not shut down cleanly";
        }
    }
    std::unique_ptr<test::ServerProcess> server;
};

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
        EXPECT_GE(std::get<p::Stats>(*stats).framesRendered, 1u);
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
    auto index = test::httpGet(server->port(), "/");
    EXPECT_EQ(index.status, 200);
    EXPECT_NE(index.contentType.find("text/html"), std::string::npos);
    EXPECT_EQ(test::httpGet(server->port(), "/../../etc/passwd").status, 404);
    EXPECT_EQ(test::httpGet(server->port(), "/%2e%2e/etc/passwd").status, 404);
}

}  // namespace
}  // namespace obscura
