#include "obscura/net/Server.h"

#include <spdlog/spdlog.h>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <nlohmann/json.hpp>

#include "obscura/net/HttpSession.h"
#include "obscura/session/WebSocketSession.h"

namespace obscura {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class Server::Listener : public std::enable_shared_from_this<Listener> {
  public:
    Listener(net::io_context& io, Server& server) : mIo(io), mAcceptor(io), mServer(server) {}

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
        if (!ec) {
            socket.set_option(tcp::no_delay(true), ec);
            std::make_shared<HttpSession>(std::move(socket), mServer)->run();
        } else {
            spdlog::warn("accept: {}", ec.message());
        }
        doAccept();
    }

    net::io_context& mIo;
    tcp::acceptor mAcceptor;
    Server& mServer;
};

Server::Server(ServerOptions options)
    : mOptions(std::move(options)),
      mCatalog(mOptions.dataDir),
      mRender(mOptions.render, mMetrics),
      mIo(mOptions.ioThreads) {
    mOptions.render.maxFramesInFlight = mOptions.limits.maxFramesInFlight;
    mContext = std::unique_ptr<SessionContext>(
        new SessionContext{mRender, mCatalog, mMetrics, mBlockingPool, mOptions.limits, {}});
}

Server::~Server() {
    stop();
    mListener.reset();
    mBlockingPool.join();
    mRender.stop();
}

Status Server::start() {
    if (Status st = mRender.start(); !st) return st;
    spdlog::info("GPU: {}", mRender.gpuDescription());
    beast::error_code ec;
    const auto address = net::ip::make_address(mOptions.host, ec);
    if (ec) return makeError("bad --host '" + mOptions.host + "'");
    mListener = std::make_shared<Listener>(mIo, *this);
    if (Status st = mListener->open({address, mOptions.port}); !st) return st;
    mPort = mListener->port();
    mListener->run();
    spdlog::info("listening on {}:{}", mOptions.host, mPort);
    return {};
}

void Server::run() {
    net::signal_set signals(mIo, SIGINT, SIGTERM);
    signals.async_wait([this](beast::error_code ec, int signal) {
        if (ec) return;
        spdlog::info("signal {}: shutting down", signal);
        stop();
    });
    std::vector<std::thread> threads;
    for (int i = 1; i < mOptions.ioThreads; ++i) threads.emplace_back([this] { mIo.run(); });
    mIo.run();
    for (auto& t : threads) t.join();
}

void Server::stop() {
    if (mContext->shuttingDown.exchange(true)) return;
    if (mListener) mListener->close();
    std::vector<std::shared_ptr<WebSocketSession>> open;
    {
        std::lock_guard lock(mSessionsMutex);
        for (auto& weak : mSessions)
            if (auto s = weak.lock()) open.push_back(std::move(s));
        mSessions.clear();
    }
    for (auto& s : open) s->shutdown("shutdown");
    // Sessions finish their close handshakes; the io_context stops when the
    // last one is gone (or after a grace period).
    auto timer = std::make_shared<net::steady_timer>(mIo, std::chrono::seconds(2));
    timer->async_wait([this, timer](beast::error_code) { mIo.stop(); });
}

void Server::addSession(const std::shared_ptr<WebSocketSession>& session) {
    std::lock_guard lock(mSessionsMutex);
    std::erase_if(mSessions, [](const auto& weak) { return weak.expired(); });
    mSessions.push_back(session);
}

std::string Server::healthJson() const {
    nlohmann::json health{{"ok", true},
                          {"gpu", mRender.gpuDescription()},
                          {"sessions", mMetrics.sessions.load()},
                          {"protocol_version", protocol::PROTOCOL_VERSION}};
    return health.dump() + "\n";
}

std::string Server::metricsText() const {
    return mMetrics.prometheusText();
}

}  // namespace obscura
