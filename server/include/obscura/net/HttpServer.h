#pragma once
// One TCP port with HTTP (GET /health, /metrics, static files of the web
// client) and WebSocket upgrades, which it hands to the layer above through
// HttpServerHooks: it knows nothing of sessions. Asio runs on a small thread
// pool; each connection has its own strand. Connection caps, TLS, signals and
// the graceful shutdown live here.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/http.hpp>

#include "obscura/net/AnyStream.h"
#include "obscura/net/ConnectionLimiter.h"
#include "obscura/net/ServerMetrics.h"
#include "obscura/net/ServiceLimits.h"
#include "obscura/util/Result.h"

namespace obscura {

struct HttpServerOptions {
    std::string host = "127.0.0.1";
    std::uint16_t port = 8080;      // 0: an ephemeral port, see HttpServer::port()
    std::filesystem::path webRoot;  // static files; index.html if present
    int ioThreads = 2;
    ServiceLimits service;
    // Non-empty: /metrics may require "Authorization: Bearer <token>".
    std::string authToken;
    // PEM certificate chain and private key: HTTPS/WSS (both or neither).
    std::filesystem::path tlsCert;
    std::filesystem::path tlsKey;
    // How long a shutdown waits for the sessions to finish their close handshakes.
    std::chrono::milliseconds shutdownGrace{2000};
};

// What the layer above supplies. All are called on I/O threads.
struct HttpServerHooks {
    using Request = boost::beast::http::request<boost::beast::http::string_body>;
    // A WebSocket upgrade that passed the origin check, on its strand:
    // `ticket` is the connection's place under the connection caps.
    std::function<void(AnyStream&& stream, Request request,
                       std::unique_ptr<ConnectionLimiter::Ticket> ticket)>
        onWebSocket;
    std::function<std::string()> healthJson;
    std::function<std::string()> metricsText;
    // Shutdown began (once): no new connections come; close the sessions.
    std::function<void()> onShutdown;
    // Whether a session is still open: shutdown waits for none (within
    // shutdownGrace) before it stops the I/O.
    std::function<bool()> sessionsOpen;
};

class HttpServer {
  public:
    HttpServer(HttpServerOptions options, ServerMetrics& metrics, HttpServerHooks hooks);
    ~HttpServer();
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    // Loads the TLS certificate, binds the port and starts accepting.
    Status start();
    // Blocks until SIGINT/SIGTERM (or stop()), then shuts down gracefully:
    // no new connections, onShutdown, and run() returns once no session is
    // open (or after shutdownGrace).
    void run();
    // Thread-safe; starts the graceful shutdown.
    void stop();
    std::uint16_t port() const { return mPort; }
    bool tls() const { return mTls != nullptr; }
    boost::asio::io_context& ioContext() { return mIo; }

    // For its HTTP connections.
    const HttpServerOptions& options() const { return mOptions; }
    const HttpServerHooks& hooks() const { return mHooks; }
    ServerMetrics& metrics() { return mMetrics; }

  private:
    class Listener;
    void beginShutdown();
    Status loadTls();
    void awaitSessionsGone(std::chrono::steady_clock::time_point deadline);

    HttpServerOptions mOptions;
    ServerMetrics& mMetrics;
    HttpServerHooks mHooks;
    std::shared_ptr<ConnectionLimiter> mConnections;
    std::uint16_t mPort = 0;
    // Destroyed before everything above (only its own I/O objects below go
    // first): its pending handlers own the connections.
    boost::asio::io_context mIo;
    std::shared_ptr<Listener> mListener;
    std::unique_ptr<boost::asio::ssl::context> mTls;  // null: plain TCP
    std::unique_ptr<boost::asio::signal_set> mSignals;
    std::unique_ptr<boost::asio::steady_timer> mShutdownTimer;
    std::atomic<bool> mStopRequested{false};
};

}  // namespace obscura
