#include "obscura/net/HttpServer.h"

#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>

#include "obscura/net/HttpSession.h"

namespace obscura {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class HttpServer::Listener : public std::enable_shared_from_this<Listener> {
  public:
    Listener(net::io_context& io, HttpServer& server)
        : mIo(io), mAcceptor(io), mBackoff(io), mServer(server) {}

    Status open(const tcp::endpoint& endpoint) {
        beast::error_code ec;
        mAcceptor.open(endpoint.protocol(), ec);
        if (!ec) mAcceptor.set_option(net::socket_base::reuse_address(true), ec);
        if (!ec) mAcceptor.bind(endpoint, ec);
        if (!ec) mAcceptor.listen(net::socket_base::max_listen_connections, ec);
        if (ec)
            return makeError("cannot listen on " + endpoint.address().to_string() + ":" +
                             std::to_string(endpoint.port()) + ": " + ec.message());
        return {};
    }
    std::uint16_t port() const { return mAcceptor.local_endpoint().port(); }
    void run() { doAccept(); }
    void close() {
        net::post(mAcceptor.get_executor(), [self = shared_from_this()] {
            beast::error_code ec;
            self->mAcceptor.close(ec);
        });
    }

  private:
    void doAccept() {
        // Each connection gets its own strand.
        mAcceptor.async_accept(net::make_strand(mIo),
                               beast::bind_front_handler(&Listener::onAccept, shared_from_this()));
    }
    void onAccept(beast::error_code ec, tcp::socket socket) {
        if (ec == net::error::operation_aborted || !mAcceptor.is_open()) return;
        if (ec) {
            // Out of file descriptors (EMFILE/ENFILE) or memory: accepting
            // again at once would fail again at once and spin a core. Wait.
            spdlog::warn("accept: {}; retrying in 100 ms", ec.message());
            mBackoff.expires_after(std::chrono::milliseconds(100));
            mBackoff.async_wait([self = shared_from_this()](beast::error_code waitEc) {
                if (!waitEc) self->doAccept();
            });
            return;
        }
        start(std::move(socket));
        doAccept();
    }

    // Over the connection caps the socket is closed at once: no HTTP reply,
    // so a flood costs the server as little as possible.
    void start(tcp::socket socket) {
        beast::error_code ec;
        const auto peer = socket.remote_endpoint(ec);
        if (ec) return;
        auto ticket = mServer.mConnections->admit(peer.address().to_string());
        if (!ticket) {
            ++mServer.mMetrics.connectionsRefused;
            socket.close(ec);
            return;
        }
        socket.set_option(tcp::no_delay(true), ec);
        beast::tcp_stream plain(std::move(socket));
        auto stream =
            mServer.mTls ? AnyStream(std::move(plain), *mServer.mTls) : AnyStream(std::move(plain));
        std::make_shared<HttpSession>(std::move(stream), mServer, std::move(ticket))->run();
    }

    net::io_context& mIo;
    tcp::acceptor mAcceptor;
    net::steady_timer mBackoff;
    HttpServer& mServer;
};

HttpServer::HttpServer(HttpServerOptions options, ServerMetrics& metrics, HttpServerHooks hooks)
    : mOptions(std::move(options)),
      mMetrics(metrics),
      mHooks(std::move(hooks)),
      mConnections(std::make_shared<ConnectionLimiter>(mOptions.service.maxConnections,
                                                       mOptions.service.maxConnectionsPerAddress)),
      mIo(mOptions.ioThreads) {}

HttpServer::~HttpServer() {
    mListener.reset();
}

Status HttpServer::start() {
    if (Status st = loadTls(); !st) return st;
    beast::error_code ec;
    const auto address = net::ip::make_address(mOptions.host, ec);
    if (ec) return makeError("bad --host '" + mOptions.host + "'");
    mListener = std::make_shared<Listener>(mIo, *this);
    if (Status st = mListener->open({address, mOptions.port}); !st) return st;
    mPort = mListener->port();
    // Installed before anyone can learn the port, so a SIGTERM right after
    // start() is queued for run() instead of killing the process.
    mSignals = std::make_unique<net::signal_set>(mIo, SIGINT, SIGTERM);
    mSignals->async_wait([this](beast::error_code error, int signal) {
        if (error) return;
        spdlog::info("signal {}: shutting down", signal);
        beginShutdown();
    });
    mListener->run();
    spdlog::info("listening on {}:{}", mOptions.host, mPort);
    return {};
}

Status HttpServer::loadTls() {
    if (mOptions.tlsCert.empty() && mOptions.tlsKey.empty()) return {};
    if (mOptions.tlsCert.empty() || mOptions.tlsKey.empty())
        return makeError("TLS needs both a certificate (tls_cert) and a key (tls_key)");
    auto context = std::make_unique<net::ssl::context>(net::ssl::context::tls_server);
    // TLS 1.2 or later only.
    context->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                         net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                         net::ssl::context::no_tlsv1_1);
    beast::error_code ec;
    context->use_certificate_chain_file(mOptions.tlsCert.string(), ec);
    if (ec) return makeError("TLS certificate " + mOptions.tlsCert.string() + ": " + ec.message());
    context->use_private_key_file(mOptions.tlsKey.string(), net::ssl::context::pem, ec);
    if (ec) return makeError("TLS key " + mOptions.tlsKey.string() + ": " + ec.message());
    mTls = std::move(context);
    spdlog::info("TLS on: https:// and wss://");
    return {};
}

namespace {

// An exception out of a handler would leave io_context::run() and, on a
// thread, call std::terminate: every session would die for one bad input.
// Handlers catch their own; this is the last line, and run() goes on.
void runCatchingExceptions(net::io_context& io) {
    for (;;) {
        try {
            io.run();
            return;
        } catch (const std::exception& e) {
            spdlog::error("I/O handler threw: {}; the server goes on", e.what());
        } catch (...) {
            spdlog::error("I/O handler threw a non-exception; the server goes on");
        }
    }
}

}  // namespace

void HttpServer::run() {
    std::vector<std::thread> threads;
    for (int i = 1; i < mOptions.ioThreads; ++i)
        threads.emplace_back([this] { runCatchingExceptions(mIo); });
    runCatchingExceptions(mIo);
    for (auto& t : threads) t.join();
}

void HttpServer::stop() {
    net::post(mIo, [this] { beginShutdown(); });
}

void HttpServer::beginShutdown() {
    if (mStopRequested.exchange(true)) return;
    if (mSignals) {
        beast::error_code ec;
        mSignals->cancel(ec);
    }
    if (mListener) mListener->close();
    // The layer above closes its sessions, each with a bye.
    if (mHooks.onShutdown) mHooks.onShutdown();
    awaitSessionsGone(std::chrono::steady_clock::now() + mOptions.shutdownGrace);
}

void HttpServer::awaitSessionsGone(std::chrono::steady_clock::time_point deadline) {
    const bool alive = mHooks.sessionsOpen && mHooks.sessionsOpen();
    if (!alive || std::chrono::steady_clock::now() >= deadline) {
        if (alive) spdlog::warn("shutdown: sessions still open after the grace period");
        // HTTP keep-alive connections would hold run() up: stop outright.
        mIo.stop();
        return;
    }
    if (!mShutdownTimer) mShutdownTimer = std::make_unique<net::steady_timer>(mIo);
    mShutdownTimer->expires_after(std::chrono::milliseconds(20));
    mShutdownTimer->async_wait(
        [this, deadline](beast::error_code) { awaitSessionsGone(deadline); });
}

}  // namespace obscura
