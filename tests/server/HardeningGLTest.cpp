// What a hostile client can do to a real obscura-server child process, and
// what it gets (docs/security.md): foreign web pages, guessed session ids,
// forged frame acks, sockets that never read, squatting before auth, floods
// of invalid input, slow HTTP, quotas. Each test failed on the server before
// these defences existed.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <nlohmann/json.hpp>

#include "RawConnection.h"
#include "ServerProcess.h"
#include "SessionTestSupport.h"
#include "TempConfig.h"
#include "UploadTestSupport.h"
#include "obscura/protocol/ClientCodec.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
namespace p = protocol;
using test::RawSocket;
using test::RawWebSocket;
using test::ServerProcess;
using test::SESSION_TIMEOUT;
using test::TempConfig;

std::string hello() {
    return p::encodeClientMessage(p::Hello{});
}

// The first error message among the next messages, acknowledging frames.
std::optional<p::ErrorMessage> errorFor(Client& c, std::uint32_t seq) {
    for (int i = 0; i < 20; ++i) {
        auto e = test::nextError(c, 10s);
        if (!e) return std::nullopt;
        if (e->seq == seq) return e;
    }
    return std::nullopt;
}

// A value from /metrics ("" when the line is missing).
std::string metric(std::uint16_t port, const std::string& name) {
    const std::string text = test::httpGet(port, "/metrics").body;
    std::smatch m;
    if (std::regex_search(text, m, std::regex("\n" + name + " ([0-9.e+]+)\n"))) return m[1];
    return "";
}

TEST(HardeningGLTest, WebSocketFromAForeignPageIsRefused) {
    ServerProcess server;
    ASSERT_TRUE(server.ok());
    const std::string own = "http://127.0.0.1:" + std::to_string(server.port());
    // Refused by the Origin check (the metric below counts both), not by a
    // failing connection.
    EXPECT_EQ(RawWebSocket::connect(server.port(), "http://evil.example"), nullptr);
    EXPECT_EQ(RawWebSocket::connect(server.port(), "null"), nullptr);
    // The server's own page, and clients that send no Origin (CLI, native).
    EXPECT_NE(RawWebSocket::connect(server.port(), own), nullptr);
    EXPECT_NE(RawWebSocket::connect(server.port(), std::nullopt), nullptr);
    EXPECT_EQ(metric(server.port(), "obscura_origins_refused_total"), "2");
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, AllowedOriginsComeFromTheConfig) {
    TempConfig config(nlohmann::json{{"allowed_origins", {"https://ward.example"}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    EXPECT_NE(RawWebSocket::connect(server.port(), "https://ward.example"), nullptr);
    EXPECT_NE(RawWebSocket::connect(server.port(), "HTTPS://WARD.example:443"), nullptr);
    EXPECT_EQ(RawWebSocket::connect(server.port(), "https://ward.example.evil.org"), nullptr);
    // With a list, the server's own origin must be on it too.
    EXPECT_EQ(
        RawWebSocket::connect(server.port(), "http://127.0.0.1:" + std::to_string(server.port())),
        nullptr);
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, SessionIdsAreRandomAndJoiningNeedsARevocableShareToken) {
    ServerProcess server;
    ASSERT_TRUE(server.ok());
    std::string ownerId, otherId;
    auto owner = test::openSmallPhantom(server, &ownerId);
    auto other = test::openSmallPhantom(server, &otherId);
    EXPECT_TRUE(std::regex_match(ownerId, std::regex("[0-9a-f]{32}"))) << ownerId;
    EXPECT_NE(ownerId, otherId);

    // The session id alone grants nothing.
    auto guesser = test::connectTo(server);
    ASSERT_TRUE(guesser->handshake().ok());
    auto refused = errorFor(*guesser, guesser->send(p::JoinSession{0, ownerId}));
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->code, p::ErrorCode::NotFound);

    const std::string token = test::shareToken(*owner);
    ASSERT_TRUE(std::regex_match(token, std::regex("[0-9a-f]{32}"))) << token;
    auto viewer = test::connectTo(server);
    ASSERT_TRUE(viewer->handshake().ok());
    viewer->send(p::JoinSession{0, token});
    ASSERT_TRUE(viewer->waitMessage("session_joined", SESSION_TIMEOUT));
    auto joined = owner->waitMessage("viewer_event", SESSION_TIMEOUT);
    ASSERT_TRUE(joined);
    EXPECT_EQ(std::get<p::ViewerEvent>(*joined).event, p::ViewerChange::Joined);
    EXPECT_EQ(std::get<p::ViewerEvent>(*joined).viewers, 1u);

    // Revoking closes the viewer and the token is dead.
    owner->send(p::RevokeShare{0, token});
    auto revoked = owner->waitMessage("share_revoked", SESSION_TIMEOUT);
    ASSERT_TRUE(revoked);
    EXPECT_EQ(std::get<p::ShareRevoked>(*revoked).viewersClosed, 1u);
    auto bye = viewer->waitMessage("bye", SESSION_TIMEOUT);
    ASSERT_TRUE(bye);
    EXPECT_EQ(std::get<p::ServerBye>(*bye).reason, "share_revoked");
    auto late = errorFor(*guesser, guesser->send(p::JoinSession{0, token}));
    ASSERT_TRUE(late);
    EXPECT_EQ(late->code, p::ErrorCode::NotFound);

    // A second viewer leaving is announced too.
    const std::string second = test::shareToken(*owner);
    auto v2 = test::connectTo(server);
    ASSERT_TRUE(v2->handshake().ok());
    v2->send(p::JoinSession{0, second});
    ASSERT_TRUE(v2->waitMessage("session_joined", SESSION_TIMEOUT));
    v2.reset();
    for (int i = 0; i < 5; ++i) {
        auto event = owner->waitMessage("viewer_event", SESSION_TIMEOUT);
        ASSERT_TRUE(event);
        if (std::get<p::ViewerEvent>(*event).event == p::ViewerChange::Left) {
            EXPECT_EQ(std::get<p::ViewerEvent>(*event).viewers, 0u);
            break;
        }
    }
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, AckForAFrameNeverSentIsBadValue) {
    ServerProcess server;
    ASSERT_TRUE(server.ok());
    auto c = test::openSmallPhantom(server);
    auto frame = test::nextAckedFrame(*c);
    ASSERT_TRUE(frame);
    auto error = errorFor(*c, c->send(p::FrameAck{0, frame->header.frameId + 1000}));
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, p::ErrorCode::BadValue);
    EXPECT_EQ(error->field, "frame_id");
    // The session goes on.
    c->send(test::orbit(50.0));
    EXPECT_TRUE(test::nextAckedFrame(*c));
    EXPECT_EQ(server.stop(), 0);
}

// A client that acks every frame id it can guess and never reads: before,
// the server queued every frame (unbounded memory); now the send queue has a
// byte cap and stale frames are dropped, while other clients are served.
TEST(HardeningGLTest, AClientThatAcksEverythingAndNeverReadsIsBoundedByTheSendQueue) {
    TempConfig config(nlohmann::json{{"security", {{"max_send_queue_bytes", 4 << 20}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    auto hostile = RawWebSocket::connect(server.port(), std::nullopt);
    ASSERT_TRUE(hostile);
    std::uint32_t seq = 1;
    auto send = [&](p::ClientMessage m) {
        std::visit([&](auto& x) { x.seq = seq++; }, m);
        return hostile->sendText(p::encodeClientMessage(m));
    };
    send(p::Hello{});
    send(p::OpenDataset{0, "demo:phantom:32"});
    p::SetQuality raw;
    raw.encoding = p::Encoding::Raw;
    raw.interactiveScale = 1.0;
    send(raw);
    send(p::SetViewport{0, 512, 512});  // 1 MiB a frame
    std::this_thread::sleep_for(2s);    // the dataset opens
    const std::uint64_t rssBefore = server.residentBytes();
    // The attacker acks what the server has queued, never more (acks for
    // frames not sent yet are refused and would keep the window shut): it
    // learns the count from /metrics, so the window stays open however fast
    // this machine renders, and it goes on until the server has had to drop
    // frames (a bounded number of steps).
    std::string dropped;
    for (std::uint32_t i = 1; i <= 4000; ++i) {
        if (!send(test::orbit(std::fmod(i * 0.5, 360.0)))) break;
        std::this_thread::sleep_for(15ms);
        if (i % 8 != 0) continue;
        const std::string rendered = metric(server.port(), "obscura_frames_rendered_total");
        const double queued = rendered.empty() ? 0.0 : std::stod(rendered) - 1.0;
        if (queued >= 1.0 && !send(p::FrameAck{0, static_cast<std::uint32_t>(queued)})) break;
        dropped = metric(server.port(), "obscura_frames_dropped_send_queue_total");
        if (!dropped.empty() && std::stod(dropped) > 0.0) break;
    }
    const std::uint64_t rssAfter = server.residentBytes();
    // A well-behaved client still gets frames meanwhile.
    auto good = test::openSmallPhantom(server);
    EXPECT_TRUE(test::nextAckedFrame(*good));
    dropped = metric(server.port(), "obscura_frames_dropped_send_queue_total");
    ASSERT_FALSE(dropped.empty());
    EXPECT_GT(std::stod(dropped), 0.0);
    // Hundreds of 1 MiB frames were produced; the server kept a few.
    EXPECT_LT(rssAfter, rssBefore + (160u << 20)) << rssBefore << " -> " << rssAfter;
    hostile.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, UnauthenticatedSocketsTakeNoSlotAndAreClosedAfterTheAuthTimeout) {
    TempConfig config(nlohmann::json{{"auth_token", "sesame"},
                                     {"limits", {{"max_sessions", 2}}},
                                     {"security", {{"auth_timeout_s", 1}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    std::vector<std::unique_ptr<RawWebSocket>> squatters;
    for (int i = 0; i < 3; ++i) {
        squatters.push_back(RawWebSocket::connect(server.port(), std::nullopt));
        ASSERT_TRUE(squatters.back());
        if (i == 0) squatters.back()->sendText(hello());  // hello but no auth
    }
    auto c = test::connectTo(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok()) << welcome.error().message;
    c->send(p::Auth{0, "sesame"});
    EXPECT_TRUE(c->waitMessage("auth_ok", SESSION_TIMEOUT));
    // Refused input does not keep a squatter alive.
    squatters[0]->sendText(p::encodeClientMessage(p::GetStats{2}));
    for (auto& s : squatters) EXPECT_TRUE(s->closedWithin(4s));
    EXPECT_EQ(metric(server.port(), "obscura_auth_timeouts_total"), "3");
    c.reset();
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, RefusedInputDoesNotResetTheIdleTimer) {
    ServerProcess server({"--idle-timeout", "2"});
    ASSERT_TRUE(server.ok());
    auto c = test::connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    const auto start = std::chrono::steady_clock::now();
    bool closed = false;
    // Three malformed messages a second: well within the input rate, so only
    // the idle timeout can end the session.
    while (std::chrono::steady_clock::now() - start < 6s && !closed) {
        c->sendText("{not json");
        std::this_thread::sleep_for(300ms);
        while (c->receive(1ms)) {
        }
        closed = c->closed();
    }
    EXPECT_TRUE(closed) << "malformed input kept the session alive past idle_timeout_s";
    EXPECT_EQ(c->closeReason(), "idle_timeout");
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, ConnectionsPerAddressAreCapped) {
    TempConfig config(nlohmann::json{{"security", {{"max_connections_per_address", 3}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    std::vector<std::unique_ptr<RawSocket>> open;
    for (int i = 0; i < 3; ++i) {
        open.push_back(std::make_unique<RawSocket>(server.port()));
        ASSERT_TRUE(open.back()->connected());
    }
    RawSocket extra(server.port());
    EXPECT_TRUE(extra.closedWithin(2s)) << "a fourth connection from one address stayed open";
    EXPECT_FALSE(open.front()->closedWithin(200ms));
    open.clear();
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(test::httpGet(server.port(), "/health").status, 200);
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, InvalidInputCountsAgainstTheRateLimitAndRepliesStaySmall) {
    TempConfig config(
        nlohmann::json{{"limits", {{"max_input_rate", 20}, {"max_input_burst", 20}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    auto ws = RawWebSocket::connect(server.port(), std::nullopt);
    ASSERT_TRUE(ws);
    ASSERT_TRUE(ws->sendText(hello()));
    ASSERT_TRUE(ws->readText(10s));  // welcome
    // A message whose type is 100 KB: the reply echoes a few hundred bytes.
    ASSERT_TRUE(ws->sendText(R"({"type":")" + std::string(100000, 'x') + R"(","seq":2})"));
    auto reply = ws->readText(10s);
    ASSERT_TRUE(reply);
    EXPECT_LT(reply->size(), 600u);
    // 300 malformed messages at once: most are refused by the rate limiter
    // before decoding, answered once, and the flood closes the connection.
    for (int i = 0; i < 300; ++i)
        if (!ws->sendText("{garbage")) break;
    int errors = 0, rateLimited = 0;
    while (auto text = ws->readText(2s)) {
        ++errors;
        if (text->find("rate_limited") != std::string::npos) ++rateLimited;
    }
    EXPECT_LE(errors, 60);
    // One reply per run of refusals: a loaded machine that reads the flood
    // slower than the bucket refills (one input per 50 ms) accepts one in
    // between and so starts a second run (CI saw 2 once).
    EXPECT_GE(rateLimited, 1);
    EXPECT_LE(rateLimited, 4);
    EXPECT_TRUE(ws->closedWithin(3s));
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, HttpHeadSendsNoBodyAndSlowRequestsAreCutOff) {
    TempConfig config(nlohmann::json{{"security", {{"http_request_timeout_s", 1}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    const std::string head = test::rawHttp(
        server.port(), "HEAD /index.html HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    const auto end = head.find("\r\n\r\n");
    ASSERT_NE(end, std::string::npos) << head;
    EXPECT_NE(head.find("Content-Length: "), std::string::npos);
    EXPECT_EQ(head.size(), end + 4) << "HEAD sent a body";
    // Slowloris: a header line trickled a byte every 200 ms is cut off.
    RawSocket slow(server.port());
    ASSERT_TRUE(slow.write("GET / HTTP/1.1\r\nHost: x\r\n"));
    const auto start = std::chrono::steady_clock::now();
    bool closed = false;
    while (!closed && std::chrono::steady_clock::now() - start < 5s) {
        slow.write("X");
        slow.readFor(200ms, &closed);
    }
    EXPECT_TRUE(closed);
    EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);
    EXPECT_EQ(server.stop(), 0);
}

TEST(HardeningGLTest, TokenFromAFileAndMetricsBehindIt) {
    const auto tokenFile =
        std::filesystem::temp_directory_path() / ("obscura-token-" + std::to_string(::getpid()));
    std::ofstream(tokenFile) << "  from-a-file \n";
    ::chmod(tokenFile.c_str(), 0600);
    TempConfig config(nlohmann::json{{"auth_token_file", tokenFile.string()},
                                     {"security", {{"metrics_require_token", true}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    EXPECT_EQ(test::httpGet(server.port(), "/metrics").status, 401);
    const std::string authorised =
        test::rawHttp(server.port(),
                      "GET /metrics HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer from-a-file\r\n"
                      "Connection: close\r\n\r\n");
    EXPECT_EQ(authorised.rfind("HTTP/1.1 200", 0), 0u) << authorised.substr(0, 80);
    EXPECT_EQ(test::httpGet(server.port(), "/health").status, 200);
    auto c = test::connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::Auth{0, "from-a-file"});
    EXPECT_TRUE(c->waitMessage("auth_ok", SESSION_TIMEOUT));
    c.reset();
    EXPECT_EQ(server.stop(), 0);
    // A token file others can read is refused at start.
    ::chmod(tokenFile.c_str(), 0644);
    ServerProcess refused({"--config", config.path()});
    EXPECT_FALSE(refused.ok());
    std::filesystem::remove(tokenFile);
}

std::uint32_t beginUpload(Client& c, const std::string& name, std::uint64_t size,
                          const std::string& sha) {
    return c.send(p::UploadBegin{0, name, name + ".nrrd", size, sha});
}

TEST(HardeningGLTest, UploadsArePrivateQuotaBoundAndGoWithTheirSession) {
    const auto uploadDir =
        std::filesystem::temp_directory_path() / ("obscura-quota-" + std::to_string(::getpid()));
    TempConfig config(nlohmann::json{{"upload_dir", uploadDir.string()},
                                     {"security", {{"upload_quota_session_bytes", 6000}}}});
    ServerProcess server({"--config", config.path()});
    ASSERT_TRUE(server.ok());
    const auto file = test::tinyNrrd();
    const std::string sha = test::sha256Of(file);
    auto a = test::connectTo(server);
    ASSERT_TRUE(a->handshake().ok());
    auto over = errorFor(*a, beginUpload(*a, "huge", 7000, sha));
    ASSERT_TRUE(over);
    EXPECT_EQ(over->code, p::ErrorCode::TooLarge);
    EXPECT_EQ(over->field, "total_size");

    beginUpload(*a, "mine", file.size(), sha);
    auto accepted = a->waitMessage("upload_accepted", SESSION_TIMEOUT);
    ASSERT_TRUE(accepted);
    p::UploadChunk chunk;
    chunk.uploadId = std::get<p::UploadAccepted>(*accepted).uploadId;
    chunk.data = file;
    a->send(chunk);
    a->send(p::UploadEnd{0, chunk.uploadId});
    ASSERT_TRUE(a->waitMessage("upload_complete", SESSION_TIMEOUT));
    // The quota is held: a second upload of the same size does not fit.
    auto second = errorFor(*a, beginUpload(*a, "again", file.size(), sha));
    ASSERT_TRUE(second);
    EXPECT_EQ(second->code, p::ErrorCode::TooLarge);

    // Another session neither sees nor opens it, and may use the same name.
    auto b = test::connectTo(server);
    ASSERT_TRUE(b->handshake().ok());
    b->send(p::ListDatasets{});
    auto listed = b->waitMessage("datasets", SESSION_TIMEOUT);
    ASSERT_TRUE(listed);
    for (const auto& d : std::get<p::Datasets>(*listed).datasets) EXPECT_NE(d.id, "upload:mine");
    auto hidden = errorFor(*b, b->send(p::OpenDataset{0, "upload:mine"}));
    ASSERT_TRUE(hidden);
    EXPECT_EQ(hidden->code, p::ErrorCode::NotFound);
    a->send(p::OpenDataset{0, "upload:mine"});
    EXPECT_TRUE(a->waitMessage("dataset_opened", SESSION_TIMEOUT));

    // The owner leaves: its upload is removed from disk.
    a.reset();
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!std::filesystem::is_empty(uploadDir) && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(50ms);
    EXPECT_TRUE(std::filesystem::is_empty(uploadDir));
    b.reset();
    EXPECT_EQ(server.stop(), 0);
    std::filesystem::remove_all(uploadDir);
}

}  // namespace
}  // namespace obscura
