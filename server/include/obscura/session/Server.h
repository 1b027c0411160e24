#pragma once
// The render server: the HttpServer (net/) with a protocol Session behind
// every WebSocket it upgrades, and what the sessions share: the render
// service (GL context), the dataset catalog, the PACS and a pool for
// blocking work. It wires the two layers: net/ never sees a session.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>

#include "obscura/net/HttpServer.h"
#include "obscura/net/ServerMetrics.h"
#include "obscura/net/ServiceLimits.h"
#include "obscura/pacs/PacsConfig.h"
#include "obscura/pacs/PacsService.h"
#include "obscura/protocol/Limits.h"
#include "obscura/session/DatasetCatalog.h"
#include "obscura/session/RenderService.h"
#include "obscura/session/SessionContext.h"
#include "obscura/util/Result.h"

namespace obscura {

class Session;

struct ServerOptions {
    std::string host = "127.0.0.1";
    std::uint16_t port = 8080;  // 0: an ephemeral port, see Server::port()
    std::filesystem::path dataDir;
    std::filesystem::path webRoot;  // static files; index.html if present
    int ioThreads = 2;
    protocol::Limits limits;
    // Defences not announced to clients (docs/security.md).
    ServiceLimits service;
    // limits.maxFramesInFlight overrides render.maxFramesInFlight.
    RenderServiceOptions render;
    // Non-empty: clients must send `auth {token}` with this value first.
    std::string authToken;
    // Where finished uploads are stored; empty: a fresh temporary directory
    // per server run, removed at exit.
    std::filesystem::path uploadDir;
    // PEM certificate chain and private key: serve HTTPS/WSS instead of
    // plain HTTP/WS (both or neither).
    std::filesystem::path tlsCert;
    std::filesystem::path tlsKey;
    // PACS nodes (docs/pacs.md); the cache defaults to <uploadDir>/pacs.
    ::obscura::pacs::PacsConfig pacs;
    // Which data files open bricked (docs/large-volumes.md).
    BrickingOptions bricking;
    // How long a shutdown waits for sessions to finish their close handshakes.
    std::chrono::milliseconds shutdownGrace{2000};
};

class Server {
  public:
    explicit Server(ServerOptions options);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Creates the GL context and binds the port.
    Status start();
    // Blocks until SIGINT/SIGTERM (or stop()), then shuts down gracefully:
    // no new connections, frames already encoded are sent, every session
    // gets `bye {reason: "shutdown"}` and a close frame, and run() returns
    // once all sessions are gone (or after shutdownGrace).
    void run() { mHttp.run(); }
    // Thread-safe; starts the graceful shutdown.
    void stop() { mHttp.stop(); }
    std::uint16_t port() const { return mHttp.port(); }
    bool tls() const { return mHttp.tls(); }

  private:
    // HttpServer's hooks.
    void startSession(AnyStream&& stream, HttpServerHooks::Request request,
                      std::unique_ptr<ConnectionLimiter::Ticket> ticket);
    void closeSessions();
    bool sessionsOpen();
    std::string healthJson() const;
    std::string metricsText() const;
    HttpServerHooks hooks();
    // Every minute: uploads older than upload_ttl_s are removed.
    void scheduleUploadExpiry();
    static RenderServiceOptions renderOptions(const ServerOptions& options);
    static HttpServerOptions httpOptions(const ServerOptions& options);

    ServerOptions mOptions;
    ServerMetrics mMetrics;
    boost::asio::thread_pool mBlockingPool{2};
    DatasetCatalog mCatalog;
    RenderService mRender;
    std::unique_ptr<pacs::PacsService> mPacs;
    std::unique_ptr<SessionContext> mContext;
    std::mutex mSessionsMutex;
    std::vector<std::weak_ptr<Session>> mSessions;
    // Destroyed before everything above (only the timer below goes first):
    // its I/O handlers own the connections and through them the sessions,
    // whose destructors still use the render service and the context.
    HttpServer mHttp;
    std::unique_ptr<boost::asio::steady_timer> mExpiryTimer;
    bool mOwnsUploadDir = false;  // a temporary directory to remove at exit
};

}  // namespace obscura
