// A real Session on Beast's in-memory stream (issue 16), as Beast tests its
// own streams: the server side's test::stream fails at its N-th operation
// (read or write, handshake and close included) for N = 0, 1, 2, ... until
// a scripted client exchange completes. Behind the session is a real
// RenderService on llvmpipe and the demo catalog. For every N nothing may
// escape and the session must end: its render client removed, its slot and
// pending count given back. The peer vanishing in the middle of a frame's
// write, and while its frame is being rendered, is survived the same way.
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/net/WebSocketConnectionImpl.h"
#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/session/Session.h"

namespace obscura {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using namespace std::chrono_literals;
using TestConnection = WebSocketConnection<beast::test::stream>;
using ClientSocket = websocket::stream<beast::test::stream>;

// What every session shares; one RenderService (one GL context) for all.
struct Service {
    Service()
        : uploadDir(std::filesystem::temp_directory_path() /
                    ("obscura-stream-test-" + std::to_string(::getpid()))),
          catalog({}, uploadDir),
          render(renderOptions(), metrics),
          context(render, catalog, metrics, pool, protocol::Limits{}, ServiceLimits{}, "") {}
    ~Service() {
        render.stop();
        pool.join();
        std::error_code ec;
        std::filesystem::remove_all(uploadDir, ec);
    }
    static RenderServiceOptions renderOptions() {
        RenderServiceOptions options;
        options.maxFramesInFlight = protocol::Limits{}.maxFramesInFlight;
        return options;
    }
    // No render client, no session slot, nothing pending.
    bool idle() const {
        return metrics.sessions == 0 && metrics.connectionsPending == 0 &&
               render.sessionMetricsText().find("client=\"") == std::string::npos;
    }

    std::filesystem::path uploadDir;
    ServerMetrics metrics;
    net::thread_pool pool{2};
    DatasetCatalog catalog;
    RenderService render;
    SessionContext context;
};

// What the client saw, in order.
struct Transcript {
    std::vector<protocol::ServerMessage> messages;
    std::vector<protocol::FrameHeader> frames;
    std::uint32_t cameraSeq = 0;
    std::uint32_t stillSeq = 0;
    bool completed = false;  // the whole script, down to the closing handshake
    std::string stoppedBy;   // why it did not complete

    bool has(std::string_view type) const {
        for (const auto& m : messages)
            if (protocol::typeOf(m) == type) return true;
        return false;
    }
    const protocol::FrameHeader* frame(std::uint32_t minSeq, bool final) const {
        for (const auto& f : frames)
            if (f.inputSeq >= minSeq && (!final || (f.flags & protocol::FRAME_FINAL) != 0))
                return &f;
        return nullptr;
    }
    bool hasFrame(std::uint32_t minSeq, bool final) const { return frame(minSeq, final); }
};

// A client that speaks the protocol through a websocket over the other end
// of the test stream, acknowledging every frame it reads.
class ScriptedClient {
  public:
    ScriptedClient(ClientSocket& ws, Transcript& transcript) : mWs(ws), mT(transcript) {}

    // hello, open_dataset, set_viewport, set_camera, get_stats,
    // request_still, bye, then the close handshake.
    net::awaitable<void> fullScript() {
        co_await openPhantom();
        mT.cameraSeq = send(protocol::SetCamera{0, protocol::Orbit{40.0, 20.0, 90.0, {}}});
        co_await until([&] { return mT.hasFrame(mT.cameraSeq, false); });
        send(protocol::GetStats{});
        co_await until([&] { return mT.has("stats"); });
        mT.stillSeq = send(protocol::RequestStill{});
        co_await until([&] { return mT.hasFrame(mT.stillSeq, true); });
        send(protocol::ClientBye{0, "done"});
        co_await until([&] { return mT.has("bye"); });
        co_await readUntilClosed();
    }

    net::awaitable<void> openPhantom() {
        co_await mWs.async_handshake("localhost", "/", net::use_awaitable);
        send(protocol::Hello{0, protocol::PROTOCOL_VERSION, protocol::MIN_PROTOCOL_VERSION,
                             "stream test"});
        co_await until([&] { return mT.has("welcome"); });
        send(protocol::OpenDataset{0, "demo:phantom:32"});
        co_await until([&] { return mT.has("dataset_opened"); });
        send(protocol::SetViewport{0, 64, 64});
    }

    // Synchronous: a test::stream write never waits (it lands in the
    // peer's buffer), and GCC 12 mishandles temporaries passed to coroutines.
    std::uint32_t send(protocol::ClientMessage message) {
        const std::uint32_t seq = ++mSeq;
        std::visit([&](auto& m) { m.seq = seq; }, message);
        const std::string text = protocol::encodeClientMessage(message);
        mWs.text(true);
        mWs.write(net::buffer(text));
        return seq;
    }

  private:
    template <typename Done>
    net::awaitable<void> until(Done done) {
        // Bounded: a session that never answers fails the script by the
        // watchdog, one that chatters by this count.
        for (int i = 0; i < 500 && !done(); ++i) co_await readOne();
        if (!done()) throw std::runtime_error("no expected reply in 500 messages");
    }

    net::awaitable<void> readOne() {
        beast::flat_buffer buffer;
        co_await mWs.async_read(buffer, net::use_awaitable);
        const std::string bytes = beast::buffers_to_string(buffer.data());
        if (mWs.got_text()) {
            auto decoded = protocol::decodeServerMessage(bytes);
            if (!decoded) throw std::runtime_error("undecodable server message: " + bytes);
            mT.messages.push_back(decoded->message);
            co_return;
        }
        auto header = protocol::decodeFrameHeader(
            {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
        if (!header) throw std::runtime_error("undecodable frame header");
        mT.frames.push_back(*header);
        send(protocol::FrameAck{0, header->frameId});
    }

    net::awaitable<void> readUntilClosed() {
        try {
            for (int i = 0; i < 500; ++i) co_await readOne();
        } catch (const boost::system::system_error& e) {
            if (e.code() != websocket::error::closed) throw;
            mT.completed = true;
        }
    }

    ClientSocket& mWs;
    Transcript& mT;
    std::uint32_t mSeq = 0;
};

// One server session on the far end of `client`, its stream failing from
// operation `failAt` on (none when nullopt).
struct ServerEnd {
    std::unique_ptr<beast::test::fail_count> failCount;
    std::weak_ptr<Session> session;
};

ServerEnd startSession(Service& service, net::io_context& io, ClientSocket& client,
                       std::optional<std::size_t> failAt, std::size_t writeSize = 0) {
    ServerEnd end;
    if (failAt) end.failCount = std::make_unique<beast::test::fail_count>(*failAt);
    beast::test::stream stream =
        end.failCount ? beast::test::stream(io, *end.failCount) : beast::test::stream(io);
    if (writeSize != 0) stream.write_size(writeSize);
    client.next_layer().connect(stream);
    ConnectionOptions options;
    options.maxMessageBytes = service.context.limits.maxMessageBytes;
    options.maxSendQueueBytes = service.context.service.maxSendQueueBytes;
    auto connection = std::make_shared<TestConnection>(std::move(stream), options, service.metrics);
    auto session = std::make_shared<Session>(connection, service.context);
    end.session = session;
    connection->start(std::move(session), std::nullopt);
    return end;
}

// Runs `io` until `done` or `timeout`; an exception out of a handler is a
// failure of the test (the server catches its own).
// `oneAtATime`: `done` is checked after every handler, not every 5 ms.
bool runUntil(net::io_context& io, const std::function<bool()>& done,
              std::chrono::milliseconds timeout, std::string& escaped, bool oneAtATime = false) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    // Work, so run_for() waits for the render threads' posts instead of
    // returning at once.
    auto work = net::make_work_guard(io);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
        try {
            if (oneAtATime)
                io.run_one_for(5ms);
            else
                io.run_for(5ms);
            if (io.stopped()) io.restart();
        } catch (const std::exception& e) {
            escaped = e.what();
            io.restart();
        }
    }
    return done();
}

// Starts `script` on `io` with a watchdog that cuts the client's stream
// when it takes longer than `timeout` (a session that stopped answering).
void spawnScript(net::io_context& io, ClientSocket& client, Transcript& transcript,
                 net::awaitable<void> script, bool& finished, net::steady_timer& watchdog,
                 std::chrono::seconds timeout = 30s) {
    watchdog.expires_after(timeout);
    watchdog.async_wait([&client](beast::error_code ec) {
        if (!ec) client.next_layer().close();
    });
    net::co_spawn(io, std::move(script), [&transcript, &finished, &watchdog](std::exception_ptr e) {
        finished = true;
        watchdog.cancel();
        if (!e) return;
        try {
            std::rethrow_exception(e);
        } catch (const std::exception& x) {
            transcript.stoppedBy = x.what();
        }
    });
}

class SessionStreamGLTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        sService = std::make_unique<Service>();
        const Status started = sService->render.start();
        ASSERT_TRUE(started) << started.message();
    }
    static void TearDownTestSuite() { sService.reset(); }

    // One run of the full script against a stream failing from `failAt` on
    // (writing at most `writeSize` bytes per operation when not 0).
    Transcript runScript(std::optional<std::size_t> failAt, std::size_t writeSize = 0) {
        Service& service = *sService;
        Transcript transcript;
        std::string escaped;
        {
            net::io_context io;
            ClientSocket client(beast::test::stream{io});
            ServerEnd server = startSession(service, io, client, failAt, writeSize);
            ScriptedClient script(client, transcript);
            bool finished = false;
            net::steady_timer watchdog(io);
            spawnScript(io, client, transcript, script.fullScript(), finished, watchdog);
            const bool ran = runUntil(
                io, [&] { return finished; }, 60s, escaped);
            EXPECT_TRUE(ran) << "failAt " << failAt.value_or(0) << ": the script hung";
            // The client is done; whatever it left, the session must end.
            client.next_layer().close();
            const bool ended = runUntil(
                io, [&] { return server.session.expired() && service.idle(); }, 20s, escaped);
            EXPECT_TRUE(ended) << "failAt " << failAt.value_or(0)
                               << ": the session did not end (sessions " << service.metrics.sessions
                               << ", pending " << service.metrics.connectionsPending << ")";
        }
        EXPECT_EQ(escaped, "") << "failAt " << failAt.value_or(0) << ": an exception escaped";
        return transcript;
    }

    static std::unique_ptr<Service> sService;
};

std::unique_ptr<Service> SessionStreamGLTest::sService;

void expectCompleteExchange(const Transcript& t) {
    EXPECT_TRUE(t.has("welcome"));
    EXPECT_TRUE(t.has("dataset_opened"));
    EXPECT_TRUE(t.has("stats"));
    EXPECT_TRUE(t.has("bye"));
    EXPECT_FALSE(t.has("error"));
    EXPECT_TRUE(t.hasFrame(t.cameraSeq, false)) << "no frame reflects set_camera";
    const protocol::FrameHeader* still = t.frame(t.stillSeq, true);
    ASSERT_NE(still, nullptr) << "no final frame for request_still";
    // A still is drawn at the full viewport (interactive frames may be scaled).
    EXPECT_EQ(still->width, 64u);
    EXPECT_EQ(still->height, 64u);
}

TEST_F(SessionStreamGLTest, ScriptCompletesOnAStreamThatNeverFails) {
    const Transcript t = runScript(std::nullopt);
    ASSERT_TRUE(t.completed) << t.stoppedBy;
    expectCompleteExchange(t);
}

// Fails operation N = 0, 1, 2, ... until the script completes; returns the
// N it completed at.
std::optional<std::size_t> sweepFailures(const std::function<Transcript(std::size_t)>& run) {
    for (std::size_t n = 0; n < 5000; ++n) {
        const Transcript t = run(n);
        if (::testing::Test::HasFailure()) {
            ADD_FAILURE() << "stopped at failAt " << n;
            return std::nullopt;
        }
        if (!t.completed) continue;
        expectCompleteExchange(t);
        return n;
    }
    return std::nullopt;
}

TEST_F(SessionStreamGLTest, FailureAtEveryOperationEndsTheSessionCleanly) {
    // The first N at which the script completes has every operation of the
    // exchange before it failed once in an earlier run.
    const auto completedAt = sweepFailures([&](std::size_t n) { return runScript(n); });
    ASSERT_TRUE(completedAt.has_value()) << "the script never completed";
    // Handshake, hello, dataset, frames and their acks, stats, still, bye and
    // close: a few dozen reads and writes.
    EXPECT_GT(*completedAt, 15u);
    std::printf("session stream: the script completed at failAt %zu\n", *completedAt);
}

TEST_F(SessionStreamGLTest, FailureAtEveryWriteOfSplitFramesEndsTheSessionCleanly) {
    // 64 bytes per write: every frame takes dozens of writes, and the
    // failure lands inside each of them in turn.
    const auto completedAt = sweepFailures([&](std::size_t n) { return runScript(n, 64); });
    ASSERT_TRUE(completedAt.has_value()) << "the script never completed";
    EXPECT_GT(*completedAt, 100u);
    std::printf("session stream, 64-byte writes: the script completed at failAt %zu\n",
                *completedAt);
}

// The client vanishes after the first bytes of a frame arrived, while the
// server is still writing it (16 bytes per write): the write fails, the
// session ends, and the next session is served.
TEST_F(SessionStreamGLTest, PeerVanishingMidWriteIsSurvived) {
    Service& service = *sService;
    std::string escaped;
    {
        net::io_context io;
        ClientSocket client(beast::test::stream{io});
        ServerEnd server = startSession(service, io, client, std::nullopt, 16);
        Transcript transcript;
        ScriptedClient script(client, transcript);
        bool finished = false;
        net::steady_timer watchdog(io);
        spawnScript(io, client, transcript, script.openPhantom(), finished, watchdog);
        ASSERT_TRUE(runUntil(
            io, [&] { return finished; }, 60s, escaped));
        ASSERT_EQ(transcript.stoppedBy, "");
        // Not reading from here on: the first frame trickles in.
        const std::uint64_t sentBefore = service.metrics.framesSent;
        ASSERT_TRUE(runUntil(
            io, [&] { return client.next_layer().buffer().size() >= 16; }, 30s, escaped, true));
        EXPECT_EQ(service.metrics.framesSent, sentBefore) << "the frame's write already ended";
        client.next_layer().close();
        EXPECT_TRUE(runUntil(
            io, [&] { return server.session.expired() && service.idle(); }, 20s, escaped));
    }
    EXPECT_EQ(escaped, "");
    const Transcript next = runScript(std::nullopt);
    EXPECT_TRUE(next.completed) << next.stoppedBy;
}

// The client vanishes right after set_camera, while its frame is being
// rendered and encoded: the frame finds the session gone or closing and
// gives its slot back; the next session is served.
TEST_F(SessionStreamGLTest, PeerVanishingMidFrameIsSurvived) {
    Service& service = *sService;
    std::string escaped;
    {
        net::io_context io;
        ClientSocket client(beast::test::stream{io});
        ServerEnd server = startSession(service, io, client, std::nullopt);
        Transcript transcript;
        ScriptedClient script(client, transcript);
        bool finished = false;
        net::steady_timer watchdog(io);
        auto vanish = [&]() -> net::awaitable<void> {
            co_await script.openPhantom();
            script.send(protocol::SetCamera{0, protocol::Orbit{10.0, 20.0, 90.0, {}}});
            client.next_layer().close();
        };
        spawnScript(io, client, transcript, vanish(), finished, watchdog);
        ASSERT_TRUE(runUntil(
            io, [&] { return finished; }, 60s, escaped));
        EXPECT_EQ(transcript.stoppedBy, "");
        EXPECT_TRUE(runUntil(
            io, [&] { return server.session.expired() && service.idle(); }, 20s, escaped));
    }
    EXPECT_EQ(escaped, "");
    const Transcript next = runScript(std::nullopt);
    EXPECT_TRUE(next.completed) << next.stoppedBy;
}

}  // namespace
}  // namespace obscura
