// Meshes over the protocol against a real obscura-server (docs/meshes.md):
// add_mesh from a demo and from a file in the server's data directory
// changes the frame, remove_mesh restores it, and bad requests (paths out
// of the data directory, missing or truncated files, singular transforms,
// unknown names) get errors while the session and another one carry on.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"

namespace obscura {
namespace {

using client::Client;
namespace p = protocol;
using test::SESSION_TIMEOUT;

// A binary STL of the axis-aligned box [lo, hi] (12 triangles).
std::string boxStl(float lo, float hi) {
    const float c[8][3] = {{lo, lo, lo}, {hi, lo, lo}, {hi, hi, lo}, {lo, hi, lo},
                           {lo, lo, hi}, {hi, lo, hi}, {hi, hi, hi}, {lo, hi, hi}};
    const int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                              {3, 7, 6}, {3, 6, 2}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
    std::string bytes(84 + 12 * 50, '\0');
    const std::uint32_t count = 12;
    std::memcpy(&bytes[80], &count, 4);
    for (int t = 0; t < 12; ++t)
        for (int k = 0; k < 3; ++k)
            std::memcpy(&bytes[84 + t * 50 + 12 + k * 12], c[faces[t][k]], 12);
    return bytes;
}

class MeshSessionGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dataDir = std::filesystem::temp_directory_path() /
                  ("obscura-mesh-session-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dataDir / "meshes");
        write(dataDir / "meshes" / "cube.stl", boxStl(-0.5f, 0.5f));
        write(dataDir / "meshes" / "truncated.stl", boxStl(-0.5f, 0.5f).substr(0, 300));
        server = std::make_unique<test::ServerProcess>(
            std::vector<std::string>{"--data", dataDir.string()});
        ASSERT_TRUE(server->ok()) << "obscura-server did not start";
    }
    void TearDown() override {
        if (server) {
            EXPECT_EQ(server->stop(), 0) << "server did not shut down cleanly";
        }
        std::filesystem::remove_all(dataDir);
    }
    static void write(const std::filesystem::path& path, const std::string& bytes) {
        std::FILE* f = std::fopen(path.c_str(), "wb");
        ASSERT_NE(f, nullptr);
        std::fwrite(bytes.data(), 1, bytes.size(), f);
        std::fclose(f);
    }

    std::filesystem::path dataDir;
    std::unique_ptr<test::ServerProcess> server;
};

// The reply (mesh_added or error) to the message with `seq`; frames on
// the way are acknowledged.
std::optional<p::ServerMessage> replyTo(Client& c, std::uint32_t seq) {
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(SESSION_TIMEOUT);
        if (!item) break;
        if (auto* frame = std::get_if<client::ReceivedFrame>(&*item)) {
            c.send(p::FrameAck{0, frame->header.frameId});
            continue;
        }
        auto* m = std::get_if<p::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* r = std::get_if<p::MeshAdded>(m); r && r->seq == seq) return *m;
        if (auto* e = std::get_if<p::ErrorMessage>(m); e && e->seq == seq) return *m;
    }
    return std::nullopt;
}

// A final raw frame of the current state.
std::vector<std::uint8_t> still(Client& c) {
    const std::uint32_t seq = c.send(p::RequestStill{});
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(c);
        if (!frame) break;
        if ((frame->header.flags & p::FRAME_FINAL) && frame->header.inputSeq >= seq)
            return frame->payload;
    }
    ADD_FAILURE() << "no final frame";
    return {};
}

std::unique_ptr<Client> openVaoPhantom(const test::ServerProcess& server) {
    auto c = test::openSmallPhantom(server);
    c->send(p::SetQuality{0, 1.0, 1.0, p::Encoding::Raw, 85});
    p::SetMethod method;
    method.name = "vao";
    method.parameters = {{"rays", 4}, {"steps", 6}};
    c->send(method);
    c->send(test::orbit(0.0, 0.0, 90.0));
    return c;
}

p::AddMesh addMesh(const std::string& name, const std::string& source, double scale) {
    p::AddMesh m;
    m.name = name;
    m.source = source;
    m.transform = {scale, 0, 0, 0, 0, scale, 0, 0, 0, 0, scale, 0, 0, 0, 0, 1};
    m.color = {0.0, 1.0, 0.0};
    return m;
}

p::ErrorMessage errorFor(Client& c, const p::ClientMessage& message) {
    const std::uint32_t seq = c.send(message);
    auto reply = replyTo(c, seq);
    EXPECT_TRUE(reply && std::holds_alternative<p::ErrorMessage>(*reply)) << p::typeOf(message);
    return reply && std::holds_alternative<p::ErrorMessage>(*reply)
               ? std::get<p::ErrorMessage>(*reply)
               : p::ErrorMessage{};
}

TEST_F(MeshSessionGLTest, DemoAndFileMeshesChangeTheFrameAndBadRequestsGetErrors) {
    auto c = openVaoPhantom(*server);
    auto other = openVaoPhantom(*server);
    const std::vector<std::uint8_t> plain = still(*c);
    ASSERT_EQ(plain.size(), 64u * 64u * 4u);

    // A demo implant 40 mm long through the 32 mm phantom.
    std::uint32_t seq = c->send(addMesh("screw", "demo:implant", 40.0));
    auto added = replyTo(*c, seq);
    ASSERT_TRUE(added && std::holds_alternative<p::MeshAdded>(*added));
    EXPECT_EQ(std::get<p::MeshAdded>(*added).name, "screw");
    EXPECT_GT(std::get<p::MeshAdded>(*added).triangles, 100u);
    const std::vector<std::uint8_t> withScrew = still(*c);
    EXPECT_NE(withScrew, plain);

    // A cube from the data directory (12 triangles) in front of the volume.
    p::AddMesh cube = addMesh("cube", "meshes/cube.stl", 8.0);
    // Between the phantom and the eye: the phantom is placed in patient
    // orientation, anterior (local -y, LPS) towards the camera's +z.
    cube.transform[7] = -24.0;
    seq = c->send(cube);
    added = replyTo(*c, seq);
    ASSERT_TRUE(added && std::holds_alternative<p::MeshAdded>(*added));
    EXPECT_EQ(std::get<p::MeshAdded>(*added).triangles, 12u);
    const std::vector<std::uint8_t> withCube = still(*c);
    EXPECT_NE(withCube, withScrew);
    // The centre pixel is the cube's green now.
    const std::size_t centre = (32u * 64u + 32u) * 4u;
    EXPECT_GT(withCube[centre + 1], withCube[centre]);

    // Bad requests: clear errors, nothing changes.
    auto e = errorFor(*c, addMesh("x", "../etc/passwd", 1.0));
    EXPECT_EQ(e.code, p::ErrorCode::BadValue);
    EXPECT_EQ(e.field, "source");
    EXPECT_NE(e.message.find(".."), std::string::npos);
    e = errorFor(*c, addMesh("x", "/etc/passwd", 1.0));
    EXPECT_EQ(e.code, p::ErrorCode::BadValue);
    e = errorFor(*c, addMesh("x", "meshes/missing.stl", 1.0));
    EXPECT_EQ(e.code, p::ErrorCode::NotFound);
    e = errorFor(*c, addMesh("x", "meshes/truncated.stl", 1.0));
    EXPECT_EQ(e.code, p::ErrorCode::BadValue);
    EXPECT_NE(e.message.find("STL"), std::string::npos);
    e = errorFor(*c, addMesh("x", "demo:teapot", 1.0));
    EXPECT_EQ(e.code, p::ErrorCode::BadValue);
    e = errorFor(*c, p::RemoveMesh{0, "nothing"});
    EXPECT_EQ(e.code, p::ErrorCode::NotFound);
    EXPECT_EQ(still(*c), withCube);

    // Removing both restores the plain frame; the other session never saw
    // a mesh.
    c->send(p::RemoveMesh{0, "cube"});
    c->send(p::RemoveMesh{0, "screw"});
    EXPECT_EQ(still(*c), plain);
    EXPECT_EQ(still(*other), plain);

    // A singular transform is refused by the decoder; the session goes on.
    other->sendText(R"({"type":"add_mesh","seq":100000,"name":"x","source":"demo:plate",)"
                    R"("transform":[1,0,0,0,0,1,0,0,0,0,0,0,0,0,0,1]})");
    auto singular = replyTo(*other, 100000);
    ASSERT_TRUE(singular && std::holds_alternative<p::ErrorMessage>(*singular));
    EXPECT_EQ(std::get<p::ErrorMessage>(*singular).field, "transform");
    EXPECT_EQ(still(*c), plain);
}

// A method that cannot draw meshes is refused with a reason, not silently
// left without frames; switching back renders again.
TEST_F(MeshSessionGLTest, MethodWithoutMeshSupportGetsAnErrorAndTheSessionGoesOn) {
    auto c = openVaoPhantom(*server);
    const std::uint32_t added = c->send(addMesh("plate", "demo:plate", 20.0));
    auto reply = replyTo(*c, added);
    ASSERT_TRUE(reply && std::holds_alternative<p::MeshAdded>(*reply));
    const std::vector<std::uint8_t> withPlate = still(*c);

    p::SetMethod dsat3d;
    dsat3d.name = "dsat3d";
    const p::ErrorMessage e = errorFor(*c, dsat3d);
    EXPECT_EQ(e.code, p::ErrorCode::BadState);
    EXPECT_NE(e.message.find("mesh"), std::string::npos) << e.message;

    p::SetMethod vao;
    vao.name = "vao";
    vao.parameters = {{"rays", 4}, {"steps", 6}};
    c->send(vao);
    EXPECT_EQ(still(*c), withPlate);
}

}  // namespace
}  // namespace obscura
