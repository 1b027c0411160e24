#include "obscura/session/Server.h"

#include <unistd.h>

#include <algorithm>

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "obscura/protocol/Version.h"
#include "obscura/render/BackgroundTasks.h"

#include "obscura/net/WebSocketConnection.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace beast = boost::beast;
namespace net = boost::asio;

namespace {

std::filesystem::path makeUploadDir(const std::filesystem::path& configured) {
    if (!configured.empty()) return configured;
    return std::filesystem::temp_directory_path() /
           ("obscura-uploads-" + std::to_string(::getpid()));
}

}  // namespace

RenderServiceOptions Server::renderOptions(const ServerOptions& options) {
    RenderServiceOptions render = options.render;
    // The window the render thread enforces is the one welcome announces.
    render.maxFramesInFlight = options.limits.maxFramesInFlight;
    return render;
}

HttpServerOptions Server::httpOptions(const ServerOptions& options) {
    HttpServerOptions http;
    http.host = options.host;
    http.port = options.port;
    http.webRoot = options.webRoot;
    http.ioThreads = options.ioThreads;
    http.service = options.service;
    http.authToken = options.authToken;
    http.tlsCert = options.tlsCert;
    http.tlsKey = options.tlsKey;
    http.shutdownGrace = options.shutdownGrace;
    return http;
}

HttpServerHooks Server::hooks() {
    HttpServerHooks h;
    h.onWebSocket = [this](AnyStream&& stream, HttpServerHooks::Request request,
                           std::unique_ptr<ConnectionLimiter::Ticket> ticket) {
        startSession(std::move(stream), std::move(request), std::move(ticket));
    };
    h.healthJson = [this] { return healthJson(); };
    h.metricsText = [this] { return metricsText(); };
    h.onShutdown = [this] { closeSessions(); };
    h.sessionsOpen = [this] { return sessionsOpen(); };
    return h;
}

Server::Server(ServerOptions options)
    : mOptions(std::move(options)),
      mCatalog(mOptions.dataDir, makeUploadDir(mOptions.uploadDir), mOptions.limits.maxVolumeBytes),
      mRender(renderOptions(mOptions), mMetrics),
      mHttp(httpOptions(mOptions), mMetrics, hooks()) {
    mOwnsUploadDir = mOptions.uploadDir.empty();
    // Large volumes open bricked; always those larger than the GPU budget.
    BrickingOptions bricking = mOptions.bricking;
    if (bricking.thresholdBytes != 0)
        bricking.thresholdBytes =
            std::min<std::uint64_t>(bricking.thresholdBytes, mOptions.render.cacheBudgetBytes);
    if (bricking.cacheDir.empty()) bricking.cacheDir = defaultServiceCacheDirectory("pyramids");
    if (bricking.cacheDir.empty())
        bricking.cacheDir = std::filesystem::temp_directory_path() / "obscura-pyramids";
    mCatalog.setBricking(std::move(bricking));
    mContext =
        std::make_unique<SessionContext>(mRender, mCatalog, mMetrics, mBlockingPool,
                                         mOptions.limits, mOptions.service, mOptions.authToken);
    mPacs = std::make_unique<pacs::PacsService>(mOptions.pacs, mCatalog.uploadDir() / "pacs");
    mContext->pacs = mPacs.get();
}

Server::~Server() {
    // run() has returned (or never ran): nothing runs on the I/O any more.
    // Pyramid builds stop first: their progress is posted to sessions'
    // strands, which go with the I/O.
    mCatalog.pyramidJobs().stop();
    mRender.stop();
    // Loads in progress finish; what they post to the I/O is dropped with it.
    mPacs->cancelAll();
    mBlockingPool.join();
    if (mOwnsUploadDir) {
        std::error_code ec;
        std::filesystem::remove_all(mCatalog.uploadDir(), ec);
    }
}

Status Server::start() {
    if (Status st = mRender.start(); !st) return st;
    spdlog::info("GPU: {}", mRender.gpuDescription());
    if (Status st = mCatalog.prepareUploadDir(); !st) return st;
    if (Status st = mPacs->prepareCache(); !st) return st;
    if (Status st = mHttp.start(); !st) return st;
    scheduleUploadExpiry();
    return {};
}

void Server::startSession(AnyStream&& stream, HttpServerHooks::Request request,
                          std::unique_ptr<ConnectionLimiter::Ticket> ticket) {
    ConnectionOptions options;
    options.maxMessageBytes = mOptions.limits.maxMessageBytes;
    options.maxSendQueueBytes = mOptions.service.maxSendQueueBytes;
    // The link adaptation's round trip (LinkEstimator.h): a ping a second
    // costs about 20 bytes each way.
    options.rttPingInterval = std::chrono::seconds(1);
    auto connection = std::make_shared<WebSocketConnection<AnyStream>>(std::move(stream), options,
                                                                       mMetrics, std::move(ticket));
    auto session = std::make_shared<Session>(connection, *mContext);
    {
        std::lock_guard lock(mSessionsMutex);
        std::erase_if(mSessions, [](const auto& weak) { return weak.expired(); });
        mSessions.push_back(session);
    }
    connection->start(std::move(session), std::move(request));
}

void Server::closeSessions() {
    mContext->shuttingDown = true;
    if (mExpiryTimer) mExpiryTimer->cancel();
    // Frames being rendered or encoded are finished and handed to their
    // sessions first (they queue ahead of the bye below).
    mRender.stop();
    std::vector<std::shared_ptr<Session>> open;
    {
        std::lock_guard lock(mSessionsMutex);
        for (auto& weak : mSessions)
            if (auto s = weak.lock()) open.push_back(std::move(s));
    }
    spdlog::info("closing {} session(s)", open.size());
    for (auto& s : open) s->shutdown("shutdown");
}

bool Server::sessionsOpen() {
    std::lock_guard lock(mSessionsMutex);
    std::erase_if(mSessions, [](const auto& weak) { return weak.expired(); });
    return !mSessions.empty();
}

void Server::scheduleUploadExpiry() {
    if (!mExpiryTimer) mExpiryTimer = std::make_unique<net::steady_timer>(mHttp.ioContext());
    mExpiryTimer->expires_after(std::chrono::seconds(
        std::clamp<std::uint32_t>(mOptions.service.uploadTtlSeconds / 4, 1, 60)));
    mExpiryTimer->async_wait([this](beast::error_code ec) {
        if (ec || mContext->shuttingDown) return;
        // Removing files blocks: on the pool, never on an I/O thread.
        net::post(mBlockingPool, [this] {
            mCatalog.expireUploads(std::chrono::seconds(mOptions.service.uploadTtlSeconds));
        });
        scheduleUploadExpiry();
    });
}

std::string Server::healthJson() const {
    nlohmann::json health{{"ok", true},
                          {"gpu", mRender.gpuDescription()},
                          {"sessions", mMetrics.sessions.load()},
                          {"protocol_version", protocol::PROTOCOL_VERSION}};
    return health.dump() + "\n";
}

std::string Server::metricsText() const {
    return mMetrics.prometheusText() + mRender.sessionMetricsText();
}

}  // namespace obscura
