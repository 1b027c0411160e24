#include "obscura/session/WebSocketSession.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <type_traits>
#include <utility>

#include <openssl/crypto.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/Handshake.h"
#include "obscura/protocol/ParameterValidation.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"
#include "obscura/render/MeshSource.h"
#include "obscura/render/Scene.h"
#include "obscura/render/TfPresetLibrary.h"
#include "obscura/session/PickRay.h"
#include "obscura/session/ProtocolMapping.h"
#include "obscura/session/RandomToken.h"
#include "obscura/util/TaskId.h"
#include "obscura/volume/LabelVolume.h"
#include "render/ao/TriangleMesh.h"

namespace obscura {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

std::uint64_t nowUs() {
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                          std::chrono::steady_clock::now().time_since_epoch())
                                          .count());
}

// The label volume open_dataset names (`labels`; "" = none), loaded from the
// catalog and checked against the dataset (obscura/volume/LabelVolume.h).
struct SessionLabels {
    std::shared_ptr<const Volume> volume;  // null: none
    std::uint64_t volumeId = 0;
    std::optional<ErrorCode> code;  // set when the labels cannot be used
    std::string error;
};

SessionLabels loadSessionLabels(DatasetCatalog& catalog, const std::string& id,
                                const std::string& requester,
                                const Result<LoadedDataset>& dataset) {
    SessionLabels labels;
    if (id.empty() || !dataset) return labels;
    auto loaded = catalog.open(id, requester);
    if (!loaded) {
        labels.code = ErrorCode::NotFound;
        labels.error = "labels: " + loaded.message();
        return labels;
    }
    if (Status s = checkLabelVolume(*loaded->volume, *dataset->volume); !s) {
        labels.code = ErrorCode::BadValue;
        labels.error = s.message();
        return labels;
    }
    labels.volume = loaded->volume;
    labels.volumeId = loaded->volumeId;
    return labels;
}

float boundingRadius(const Volume& volume) {
    Scene scene;
    scene.volume = std::shared_ptr<const Volume>(&volume, [](const Volume*) {});
    return scene.boundingRadius();
}

}  // namespace

WebSocketSession::WebSocketSession(AnyStream&& stream, SessionContext& context,
                                   std::unique_ptr<ConnectionLimiter::Ticket> ticket)
    : mWs(std::move(stream)),
      mIdleTimer(mWs.get_executor()),
      mDeadline(mWs.get_executor()),
      mContext(context),
      mTicket(std::move(ticket)),
      mRate(context.limits),
      mAuthorized(context.authToken.empty()) {
    // Unguessable: a session id names a session in logs and session_joined,
    // but never grants access (viewers need a share token).
    mSessionId = randomToken();
    beast::error_code ec;
    const auto endpoint = beast::get_lowest_layer(mWs).socket().remote_endpoint(ec);
    if (!ec) mPeer = endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

WebSocketSession::~WebSocketSession() {
    if (mRegistered) {
        mContext.renderService.removeClient(mClientId);
        --mContext.metrics.sessions;
    }
    if (mPending) --mContext.metrics.connectionsPending;
    mContext.shares.removeSession(mSessionId);
    if (mUploadReserved != 0) mContext.catalog.releaseUploadBytes(mSessionId, mUploadReserved);
    // The session's uploads go with it; removing files blocks, so on the pool.
    net::post(mContext.blockingPool, [&catalog = mContext.catalog, id = mSessionId] {
        try {
            catalog.releaseUploads(id);
        } catch (const std::exception& e) {
            spdlog::error("releasing the uploads of session {}: {}", id, e.what());
        }
    });
    spdlog::info("session {} ({}) ended", mSessionId, mPeer);
}

void WebSocketSession::run(beast::http::request<beast::http::string_body> request) {
    beast::get_lowest_layer(mWs).expires_never();
    mWs.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    mWs.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(beast::http::field::server, "obscura-server");
    }));
    mWs.read_message_max(mContext.limits.maxMessageBytes);
    mWs.async_accept(request,
                     beast::bind_front_handler(&WebSocketSession::onAccept, shared_from_this()));
}

void WebSocketSession::onAccept(beast::error_code ec) {
    if (ec) return fail(ec, "accept");
    if (mContext.shuttingDown) return closeWith(websocket::close_code::going_away, "shutdown");
    // No slot yet: slots count only sessions that finished hello (and auth),
    // so sockets that never do cannot lock everyone out. They get
    // auth_timeout_s to finish.
    mPending = true;
    ++mContext.metrics.connectionsPending;
    armDeadline(std::chrono::seconds(mContext.service.authTimeoutSeconds), "auth_timeout");
    doRead();
}

bool WebSocketSession::admit() {
    if (mRegistered) return true;
    // Take a slot atomically: two connections racing for the last one must
    // not both get it.
    auto& sessions = mContext.metrics.sessions;
    auto current = sessions.load();
    do {
        if (current >= static_cast<decltype(current)>(mContext.limits.maxSessions)) {
            sendError(std::nullopt, ErrorCode::TooLarge,
                      "server full: max_sessions (" + std::to_string(mContext.limits.maxSessions) +
                          ") sessions are open");
            closeWith(websocket::close_code::try_again_later, "server_full");
            return false;
        }
    } while (!sessions.compare_exchange_weak(current, current + 1));
    mPending = false;
    --mContext.metrics.connectionsPending;
    mDeadline.cancel();
    ++mContext.metrics.sessionsTotal;
    mClientId = mContext.renderService.addClient(weak_from_this());
    mRegistered = true;
    spdlog::info("session {} ({}) admitted", mSessionId, mPeer);
    armIdleTimer();
    return true;
}

void WebSocketSession::armDeadline(std::chrono::seconds after, const char* why) {
    mDeadline.expires_after(after);
    mDeadline.async_wait([weak = weak_from_this(), why](beast::error_code ec) {
        if (ec) return;  // admitted, or closed in time
        auto self = weak.lock();
        if (!self) return;
        if (!self->mClosing) {
            ++self->mContext.metrics.authTimeouts;
            spdlog::info("session {} ({}): {}", self->mSessionId, self->mPeer, why);
            self->closeWith(websocket::close_code::policy_error, why);
            // The close itself gets a deadline too (armed by closeWith).
            return;
        }
        // Closing, and the peer reads nothing: the close frame cannot go
        // out. Drop the TCP connection.
        beast::error_code ignored;
        beast::get_lowest_layer(self->mWs).socket().close(ignored);
    });
}

void WebSocketSession::doRead() {
    mWs.async_read(mBuffer,
                   beast::bind_front_handler(&WebSocketSession::onRead, shared_from_this()));
}

void WebSocketSession::onRead(beast::error_code ec, std::size_t) {
    if (ec == websocket::error::closed) return;
    if (ec == websocket::error::message_too_big) {
        sendError(std::nullopt, ErrorCode::TooLarge, "message over max_message_bytes");
        return closeWith(websocket::close_code::too_big, "message too large");
    }
    if (ec) return fail(ec, "read");
    if (mClosing) return;
    if (!admitInputRate()) {
        mBuffer.consume(mBuffer.size());
        if (!mClosing) doRead();
        return;
    }
    if (!mWs.got_text()) {
        const std::string bytes = beast::buffers_to_string(mBuffer.data());
        mBuffer.consume(mBuffer.size());
        onBinary({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
        if (!mClosing) doRead();
        return;
    }
    const std::string text = beast::buffers_to_string(mBuffer.data());
    mBuffer.consume(mBuffer.size());
    try {
        handleText(text);
    } catch (const std::exception& e) {
        spdlog::error("session {}: {}", mSessionId, e.what());
        sendError(std::nullopt, ErrorCode::Internal, "internal error");
    }
    if (!mClosing) doRead();
}

void WebSocketSession::handleText(std::string_view text) {
    auto decoded = protocol::decodeClientMessage(text, mContext.limits);
    if (!decoded) {
        ++mContext.metrics.inputErrors;
        const protocol::ErrorMessage error = protocol::toErrorMessage(decoded.error());
        sendMessage(error);
        if (!mGreeted) closeWith(websocket::close_code::policy_error, "expected hello");
        return;
    }
    acceptInput(decoded->message);
}

bool WebSocketSession::admitInputRate() {
    auto ok = mRate.accept(nowUs());
    if (ok) {
        mRateRefusals = 0;
        return true;
    }
    ++mContext.metrics.inputErrors;
    ++mContext.metrics.inputRateLimited;
    // One reply per run of refusals: answering each would let a flood cost
    // the server as much output as input.
    if (++mRateRefusals == 1) sendError(std::nullopt, ErrorCode::RateLimited, ok.error().message);
    if (mRateRefusals > mContext.limits.maxInputBurst)
        closeWith(websocket::close_code::policy_error, "input rate limit exceeded");
    return false;
}

// Checks every input (JSON or binary) goes through before its handler. Only
// input that passes them counts as activity for the idle timeout.
void WebSocketSession::acceptInput(const protocol::ClientMessage& message) {
    const std::uint32_t seq = protocol::seqOf(message);
    if (auto ok = mSeq.accept(seq); !ok) {
        ++mContext.metrics.inputErrors;
        return sendError(seq, ok.error().code, ok.error().message, ok.error().field);
    }
    if (!mGreeted && !std::holds_alternative<protocol::Hello>(message)) {
        sendError(seq, ErrorCode::BadState, "the first message must be hello");
        return closeWith(websocket::close_code::policy_error, "expected hello");
    }
    if (refuseUnauthorized(message)) return;
    mLastSeq = seq;
    if (mRegistered) armIdleTimer();
    handleMessage(message);
}

void WebSocketSession::handleMessage(const protocol::ClientMessage& message) {
    const std::uint32_t seq = protocol::seqOf(message);
    if (refuseIfViewer(message)) return;
    // The handler table: the overload of on() for the message's type
    // (SessionHandlers.cpp, StateHandlers.cpp and the files of each feature).
    std::visit([&](const auto& m) { on(seq, m); }, message);
}

void WebSocketSession::on(std::uint32_t seq, const protocol::OpenDataset& m) {
    // Loading blocks: do it on the pool, then come back to the strand.
    auto self = shared_from_this();
    runBlocking(seq, [self, seq, id = m.datasetId, labelsId = m.labels] {
        auto loaded = self->mContext.catalog.open(id, self->mSessionId);
        auto labels = loadSessionLabels(self->mContext.catalog, labelsId, self->mSessionId, loaded);
        net::post(self->mWs.get_executor(), [self, seq, loaded = std::move(loaded),
                                             labels = std::move(labels)] {
            if (self->mClosing) return;
            if (!loaded) {
                return self->sendError(seq, ErrorCode::NotFound, loaded.message(), "dataset_id");
            }
            if (labels.code) return self->sendError(seq, *labels.code, labels.error, "labels");
            self->showDataset(seq, *loaded, labels.volume, labels.volumeId);
        });
    });
}

// add_mesh: reading and parsing a file blocks, so on the pool; the scene
// changes on the strand. Errors name the field at fault.
void WebSocketSession::on(std::uint32_t, const protocol::AddMesh& m) {
    glm::mat4 transform(1.0f);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            transform[c][r] = static_cast<float>(m.transform[static_cast<std::size_t>(r * 4 + c)]);
    auto self = shared_from_this();
    runBlocking(m.seq, [self, m, transform] {
        auto loaded = loadClientMesh(self->mContext.catalog.dataDir(), m.source, transform);
        net::post(self->mWs.get_executor(), [self, m, loaded = std::move(loaded)]() mutable {
            if (self->mClosing) return;
            if (!loaded) {
                const std::string& why = loaded.message();
                const bool tooLarge = why.find("over the limit") != std::string::npos;
                const bool missing = why.find("no mesh file") != std::string::npos ||
                                     why.find("cannot open") != std::string::npos;
                const bool transformAtFault = why.find("transform") != std::string::npos;
                return self->sendError(m.seq,
                                       tooLarge  ? ErrorCode::TooLarge
                                       : missing ? ErrorCode::NotFound
                                                 : ErrorCode::BadValue,
                                       why, transformAtFault ? "transform" : "source");
            }
            loaded->name = m.name;
            loaded->colour = glm::vec3(m.color[0], m.color[1], m.color[2]);
            loaded->opacity = static_cast<float>(m.opacity);
            std::vector<MeshInstance> meshes = self->mState.meshes;
            std::erase_if(meshes, [&](const MeshInstance& x) { return x.name == m.name; });
            meshes.push_back(std::move(*loaded));
            if (Status st = validateSceneMeshes(meshes); !st)
                return self->sendError(m.seq, ErrorCode::TooLarge, st.message(), "source");
            const std::uint64_t triangles = meshes.back().mesh->triangleCount();
            self->mState.meshes = std::move(meshes);
            self->sendMessage(protocol::MeshAdded{m.seq, m.name, triangles});
            self->submitState(std::max(m.seq, self->mLastSeq));
        });
    });
}

void WebSocketSession::showDataset(std::uint32_t seq, const LoadedDataset& loaded,
                                   std::shared_ptr<const Volume> labels, std::uint64_t labelsId) {
    auto& s = mState;
    s.volume = loaded.volume;
    s.volumeId = loaded.volumeId;
    s.labels = std::move(labels);
    s.labelsId = labelsId;
    const std::string preset = defaultPresetFor(*s.volume);
    auto tf = TransferFunction::load(preset, s.volume->valueRange());
    if (tf) s.transferFunction = std::move(*tf);
    s.camera = Camera::orbit(30.0f, 20.0f, 2.6f, boundingRadius(*s.volume));
    mHasDataset = true;
    dropSliceViews(seq);
    sendMessage(protocol::DatasetOpened{seq, loaded.info, tf ? preset : std::string()});
    submitState(std::max(seq, mLastSeq));
}

template <typename Work>
void WebSocketSession::runBlocking(std::uint32_t seq, Work work) {
    net::post(mContext.blockingPool, [self = shared_from_this(), seq, work = std::move(work)] {
        // A pool thread must never see an exception (std::terminate would end
        // every session): it becomes this session's error.
        try {
            work();
        } catch (const std::exception& e) {
            spdlog::error("session {}: blocking work failed: {}", self->mSessionId, e.what());
            net::post(self->mWs.get_executor(), [self, seq] {
                self->sendError(seq, ErrorCode::Internal,
                                "the server could not finish this request (out of memory?)");
            });
        }
    });
}

void WebSocketSession::submitState(std::uint32_t seq) {
    if (!mHasDataset) return;
    mContext.renderService.update(mClientId, mState, seq);
}

void WebSocketSession::clientAck(std::uint32_t seq, std::uint32_t frameId) {
    // An ack for a frame never sent would open the window for frames the
    // client has not read: flow control would be the client's to switch off.
    if (frameId == 0 || frameId > mHighestSentFrame)
        return sendError(seq, ErrorCode::BadValue, "frame_id was never sent", "frame_id");
    mContext.renderService.acknowledge(mClientId, frameId);
}

void WebSocketSession::releaseFrame(std::uint32_t frameId, std::uint16_t viewId) {
    if (viewId != 0) return mSliceViews.release(viewId, frameId);
    mContext.renderService.release(mClientId, frameId);
}

void WebSocketSession::deliverFrame(std::uint32_t frameId, FrameBytes bytes) {
    net::post(mWs.get_executor(), [self = shared_from_this(), frameId, bytes = std::move(bytes)] {
        if (!bytes || self->mClosing) {
            self->releaseFrame(frameId);
            return;
        }
        self->enqueue(Outgoing{nullptr, bytes, frameId});
    });
}

void WebSocketSession::deliverProgressiveFrame(std::uint32_t frameId, FrameBytes bytes,
                                               protocol::Progress progress) {
    net::post(mWs.get_executor(), [self = shared_from_this(), frameId, bytes = std::move(bytes),
                                   progress = std::move(progress)] {
        if (!bytes || self->mClosing) {
            self->releaseFrame(frameId);
            return;
        }
        // The frame's sample count and error go out just before it.
        self->sendMessage(progress);
        self->enqueue(Outgoing{nullptr, bytes, frameId});
    });
}

void WebSocketSession::deliverMessage(protocol::ServerMessage message) {
    net::post(mWs.get_executor(), [self = shared_from_this(), message = std::move(message)] {
        if (!self->mClosing) self->sendMessage(message);
    });
}

void WebSocketSession::watchedSessionEnded(std::string reason) {
    shutdown(std::move(reason));
}

bool WebSocketSession::refuseIfViewer(const protocol::ClientMessage& message) {
    if (!mViewer) return false;
    const bool allowed = std::holds_alternative<protocol::FrameAck>(message) ||
                         std::holds_alternative<protocol::GetStats>(message) ||
                         std::holds_alternative<protocol::ClientBye>(message);
    if (allowed) return false;
    sendError(protocol::seqOf(message), ErrorCode::BadState,
              "a viewer may only send frame_ack, get_stats and bye");
    return true;
}

void WebSocketSession::on(std::uint32_t, const protocol::JoinSession& m) {
    if (mHasDataset)
        return sendError(m.seq, ErrorCode::BadState,
                         "a session with a dataset cannot join another");
    // One answer for a wrong token and a session that is gone: nothing
    // tells a guesser whether a token was ever live.
    const auto owner = mContext.shares.sessionOf(m.shareToken);
    if (!owner || *owner == mSessionId)
        return sendError(m.seq, ErrorCode::NotFound, "no live share token like that",
                         "share_token");
    auto joined = mContext.renderService.addViewer(
        *owner, mClientId, mContext.limits.maxViewersPerSession, m.shareToken);
    if (!joined) {
        const bool full = joined.error() == ErrorCode::TooLarge;
        return sendError(
            m.seq, joined.error(),
            full ? "session has max_viewers_per_session viewers" : "no live share token like that",
            "share_token");
    }
    mViewer = true;
    spdlog::info("session {} watches {}", mSessionId, *owner);
    protocol::SessionJoined reply;
    reply.seq = m.seq;
    reply.sessionId = *owner;
    reply.role = protocol::SessionRole::Viewer;
    reply.viewers = *joined;
    sendMessage(reply);
}

void WebSocketSession::on(std::uint32_t, const protocol::CreateShare& m) {
    auto token = mContext.shares.create(mSessionId, mContext.service.maxSharesPerSession);
    if (!token) return sendError(m.seq, ErrorCode::TooLarge, token.message());
    spdlog::info("session {}: share token created", mSessionId);
    sendMessage(protocol::ShareCreated{m.seq, *token});
}

void WebSocketSession::on(std::uint32_t, const protocol::RevokeShare& m) {
    if (!mContext.shares.revoke(m.shareToken, mSessionId))
        return sendError(m.seq, ErrorCode::NotFound,
                         "no live share token of this session like that", "share_token");
    const std::uint32_t closed = mContext.renderService.revokeShare(mClientId, m.shareToken);
    spdlog::info("session {}: share token revoked, {} viewer(s) closed", mSessionId, closed);
    sendMessage(protocol::ShareRevoked{m.seq, m.shareToken, closed});
}

void WebSocketSession::on(std::uint32_t, const protocol::Pick& m) {
    if (!mHasDataset) return sendError(m.seq, ErrorCode::BadState, "no dataset open");
    if (!m.view.empty()) return pickOnView(m);  // ViewHandlers.cpp
    if (m.x >= static_cast<std::uint32_t>(mState.viewport.x))
        return sendError(m.seq, ErrorCode::OutOfRange, "x must be below the viewport width", "x");
    if (m.y >= static_cast<std::uint32_t>(mState.viewport.y))
        return sendError(m.seq, ErrorCode::OutOfRange, "y must be below the viewport height", "y");
    // One ray on the CPU: microseconds even for large volumes, so it runs
    // right here on the strand.
    const auto hit = pickRay(mState, {static_cast<int>(m.x), static_cast<int>(m.y)});
    protocol::PickResult result;
    result.seq = m.seq;
    result.hit = hit.has_value();
    if (hit) {
        result.position = {hit->world.x, hit->world.y, hit->world.z};
        result.voxel = hit->voxel;
        result.value = hit->value;
    }
    sendMessage(result);
}

void WebSocketSession::sendMessage(const protocol::ServerMessage& message) {
    enqueue(Outgoing{std::make_shared<const std::string>(protocol::encodeServerMessage(message)),
                     nullptr});
}

void WebSocketSession::sendError(std::optional<std::uint32_t> seq, ErrorCode code,
                                 std::string message, std::string field) {
    protocol::ErrorMessage error;
    error.seq = seq;
    error.code = code;
    error.message = std::move(message);
    error.field = std::move(field);
    sendMessage(error);
}

void WebSocketSession::enqueue(Outgoing out) {
    if (mClosing) {
        if (out.binary) releaseFrame(out.frameId, out.viewId);
        return;
    }
    const std::uint64_t cap = mContext.service.maxSendQueueBytes;
    const std::uint64_t size = out.size();
    // A peer that does not read makes the queue grow: frames waiting behind
    // the one being written are stale and go first (the window reopens for
    // newer ones); replies are never dropped.
    if (mQueuedTextBytes + mQueuedFrameBytes + size > cap) dropWaitingFrames();
    if (!out.binary && mQueuedTextBytes + size > cap)
        return closeWith(websocket::close_code::policy_error,
                         "send queue over max_send_queue_bytes: the peer does not read");
    if (out.binary) {
        mQueuedFrameBytes += size;
        if (out.viewId == 0) mHighestSentFrame = std::max(mHighestSentFrame, out.frameId);
    } else {
        mQueuedTextBytes += size;
    }
    mQueue.push_back(std::move(out));
    if (mQueue.size() == 1) doWrite();
}

void WebSocketSession::dropWaitingFrames() {
    if (mQueue.size() <= 1) return;  // the front is being written
    std::uint32_t dropped = 0;
    for (auto it = mQueue.begin() + 1; it != mQueue.end();) {
        if (!it->binary) {
            ++it;
            continue;
        }
        mQueuedFrameBytes -= it->size();
        releaseFrame(it->frameId, it->viewId);
        it = mQueue.erase(it);
        ++dropped;
    }
    mContext.metrics.framesDropped += dropped;
    mContext.metrics.framesDroppedQueue += dropped;
}

void WebSocketSession::doWrite() {
    Outgoing& out = mQueue.front();
    mWs.binary(out.binary != nullptr);
    auto handler = beast::bind_front_handler(&WebSocketSession::onWrite, shared_from_this());
    if (out.binary)
        mWs.async_write(net::buffer(*out.binary), std::move(handler));
    else
        mWs.async_write(net::buffer(*out.text), std::move(handler));
}

void WebSocketSession::onWrite(beast::error_code ec, std::size_t bytes) {
    if (ec) return fail(ec, "write");
    mContext.metrics.bytesSent += bytes;
    const Outgoing& sent = mQueue.front();
    if (sent.binary) {
        ++mContext.metrics.framesSent;
        mQueuedFrameBytes -= sent.size();
    } else {
        mQueuedTextBytes -= sent.size();
    }
    mQueue.pop_front();
    if (!mQueue.empty()) return doWrite();
    if (mClosing) startClose();
}

void WebSocketSession::closeWith(websocket::close_code code, std::string reason) {
    if (mClosing) return;
    mIdleTimer.cancel();
    mContext.shares.removeSession(mSessionId);
    // A peer that reads nothing would hold the close (and this slot) forever.
    armDeadline(std::chrono::seconds(5), "close");
    // The close frame carries the same reason as the bye.
    mCloseReason = websocket::close_reason(code);
    mCloseReason.reason = reason.substr(0, 120);
    if (code == websocket::close_code::normal || code == websocket::close_code::going_away) {
        // Let queued replies and frames (and the bye) go out first.
        protocol::ServerBye bye;
        bye.reason = reason;
        sendMessage(bye);
    } else {
        spdlog::warn("session {} ({}): closing: {}", mSessionId, mPeer, reason);
        // Frames not yet started are dropped: the peer broke the protocol.
        // Queued text (the error saying why) still goes out.
        dropWaitingFrames();
    }
    mClosing = true;
    if (mQueue.empty()) startClose();
}

void WebSocketSession::startClose() {
    if (mCloseStarted) return;
    mCloseStarted = true;
    mUpload.reset();
    mWs.async_close(mCloseReason, [self = shared_from_this()](beast::error_code) {});
}

void WebSocketSession::shutdown(std::string reason) {
    net::dispatch(mWs.get_executor(), [self = shared_from_this(), reason = std::move(reason)] {
        self->closeWith(websocket::close_code::going_away, reason);
    });
}

void WebSocketSession::fail(beast::error_code ec, const char* what) {
    if (ec == net::error::operation_aborted || ec == websocket::error::closed) return;
    spdlog::info("session {} ({}): {}: {}", mSessionId, mPeer, what, ec.message());
}

// --- Connection policy: binary input, authentication, idle timeout ---------

void WebSocketSession::onBinary(std::span<const std::uint8_t> bytes) {
    const bool upload = bytes.size() >= protocol::UPLOAD_CHUNK_MAGIC.size() &&
                        std::equal(protocol::UPLOAD_CHUNK_MAGIC.begin(),
                                   protocol::UPLOAD_CHUNK_MAGIC.end(), bytes.begin());
    if (!upload) {
        // The only binary input is an OBSU upload chunk.
        ++mContext.metrics.inputErrors;
        return closeWith(websocket::close_code::policy_error, "binary message is not OBSU");
    }
    auto chunk = protocol::decodeUploadChunkFrame(bytes, mContext.limits);
    if (!chunk) {
        ++mContext.metrics.inputErrors;
        return sendMessage(protocol::toErrorMessage(chunk.error()));
    }
    try {
        acceptInput(std::move(*chunk));
    } catch (const std::exception& e) {
        spdlog::error("session {}: {}", mSessionId, e.what());
        sendError(std::nullopt, ErrorCode::Internal, "internal error");
    }
}

bool WebSocketSession::refuseUnauthorized(const protocol::ClientMessage& message) {
    if (mAuthorized) return false;
    const bool allowed = std::holds_alternative<protocol::Hello>(message) ||
                         std::holds_alternative<protocol::Auth>(message) ||
                         std::holds_alternative<protocol::ClientBye>(message);
    if (allowed) return false;
    ++mContext.metrics.inputErrors;
    sendError(protocol::seqOf(message), ErrorCode::Unauthorized,
              "authentication required: send auth {token} first");
    return true;
}

void WebSocketSession::on(std::uint32_t, const protocol::Auth& m) {
    if (mAuthorized) {
        // No token configured, or already authenticated: nothing to check.
        protocol::AuthOk ok;
        ok.seq = m.seq;
        return sendMessage(ok);
    }
    const std::string& expected = mContext.authToken;
    // Constant time, so the comparison does not leak how much matched.
    const bool match = m.token.size() == expected.size() &&
                       CRYPTO_memcmp(m.token.data(), expected.data(), expected.size()) == 0;
    if (!match) {
        ++mAuthFailures;
        spdlog::warn("session {} ({}): refused token", mSessionId, mPeer);
        sendError(m.seq, ErrorCode::Unauthorized, "token refused", "token");
        if (mAuthFailures >= 3) closeWith(websocket::close_code::policy_error, "unauthorized");
        return;
    }
    mAuthorized = true;
    if (!admit()) return;
    protocol::AuthOk ok;
    ok.seq = m.seq;
    sendMessage(ok);
}

void WebSocketSession::listDatasets(std::uint32_t seq) {
    // Describing a dataset never listed loads it once: off the strand.
    auto self = shared_from_this();
    runBlocking(seq, [self, seq] {
        auto datasets = self->mContext.catalog.list(self->mSessionId);
        net::post(self->mWs.get_executor(), [self, seq, datasets = std::move(datasets)]() mutable {
            self->sendMessage(protocol::Datasets{seq, std::move(datasets)});
        });
    });
}

void WebSocketSession::armIdleTimer() {
    const std::uint32_t seconds = mContext.limits.idleTimeoutSeconds;
    if (seconds == 0 || mClosing) return;
    mIdleTimer.expires_after(std::chrono::seconds(seconds));
    // A weak reference: the timer must not keep a finished session alive.
    mIdleTimer.async_wait([weak = weak_from_this()](beast::error_code ec) {
        if (ec) return;  // re-armed or cancelled
        if (auto self = weak.lock()) {
            spdlog::info("session {} ({}): idle timeout", self->mSessionId, self->mPeer);
            self->closeWith(websocket::close_code::normal, "idle_timeout");
        }
    });
}

// --- Uploads (PROTOCOL.md "Upload") -----------------------------------------

void WebSocketSession::on(std::uint32_t, const protocol::UploadBegin& m) {
    if (mUpload)
        return sendError(m.seq, ErrorCode::BadState, "an upload is in progress (one at a time)");
    if (!DatasetCatalog::acceptsUploadFileName(m.fileName))
        return sendError(m.seq, ErrorCode::BadValue,
                         "file_name must be a plain file name with a known volume suffix "
                         "(.nrrd, .nii, .nii.gz, .mhd, .mha, .vtk, .vti, .raw, .tif, ...)",
                         "file_name");
    auto id = mContext.catalog.uploadId(m.name, mSessionId);
    if (!id) return sendError(m.seq, ErrorCode::BadValue, id.message(), "name");
    // The quota is taken before a byte is stored, for the declared size.
    const auto& service = mContext.service;
    if (Status quota = mContext.catalog.reserveUploadBytes(mSessionId, m.totalSize,
                                                           service.uploadQuotaSessionBytes,
                                                           service.uploadQuotaTotalBytes);
        !quota)
        return sendError(m.seq, ErrorCode::TooLarge, quota.message(), "total_size");
    const std::uint32_t uploadId = nextTaskId();
    const auto directory = mContext.catalog.uploadDir() /
                           (std::to_string(::getpid()) + "-" + std::to_string(uploadId));
    auto upload = UploadReceiver::begin(m, uploadId, *id, directory);
    if (!upload) {
        mContext.catalog.releaseUploadBytes(mSessionId, m.totalSize);
        return sendMessage(protocol::toErrorMessage(upload.error()));
    }
    mUpload = std::move(*upload);
    mUploadReserved = m.totalSize;
    mUploadProgressStep = 0;
    protocol::UploadAccepted accepted;
    accepted.seq = m.seq;
    accepted.uploadId = uploadId;
    accepted.maxChunkBytes = mContext.limits.maxUploadChunkBytes;
    sendMessage(accepted);
}

void WebSocketSession::on(std::uint32_t, const protocol::UploadChunk& m) {
    if (!mUpload || mUpload->id() != m.uploadId)
        return sendError(m.seq, ErrorCode::NotFound, "no such upload in progress", "upload_id");
    if (auto ok = mUpload->append(m); !ok) {
        // A broken sequence cannot be resumed: the upload is abandoned.
        mUpload.reset();
        mContext.catalog.releaseUploadBytes(mSessionId, mUploadReserved);
        mUploadReserved = 0;
        return sendMessage(protocol::toErrorMessage(ok.error()));
    }
    // Progress at every tenth of the file, not per chunk.
    const std::uint64_t step =
        mUpload->received() * 10 / std::max<std::uint64_t>(1, mUpload->total());
    if (step > mUploadProgressStep) {
        mUploadProgressStep = step;
        protocol::Progress progress;
        progress.seq = m.seq;
        progress.taskId = mUpload->id();
        progress.fraction = static_cast<double>(mUpload->received()) /
                            static_cast<double>(std::max<std::uint64_t>(1, mUpload->total()));
        progress.message = "receiving";
        sendMessage(progress);
    }
}

void WebSocketSession::on(std::uint32_t, const protocol::UploadEnd& m) {
    if (!mUpload || mUpload->id() != m.uploadId)
        return sendError(m.seq, ErrorCode::NotFound, "no such upload in progress", "upload_id");
    std::shared_ptr<UploadReceiver> upload(std::move(mUpload));
    // From here the reservation belongs to the stored upload, or is given
    // back below when the file does not make a dataset.
    const std::uint64_t reserved = std::exchange(mUploadReserved, 0);
    protocol::Progress verifying;
    verifying.seq = m.seq;
    verifying.taskId = upload->id();
    verifying.fraction = 1.0;
    verifying.message = "verifying";
    sendMessage(verifying);
    auto file = upload->finish();
    if (!file) {
        mContext.catalog.releaseUploadBytes(mSessionId, reserved);
        protocol::DecodeError error = file.error();
        error.seq = m.seq;
        return sendMessage(protocol::toErrorMessage(error));
    }
    // Loading checks that the file is a volume: on the pool, like open_dataset.
    auto self = shared_from_this();
    runBlocking(m.seq, [self, upload, seq = m.seq, path = *file, reserved] {
        auto added =
            self->mContext.catalog.addUpload(upload->datasetId(), path, self->mSessionId, reserved);
        if (!added) {
            upload->discard();
            self->mContext.catalog.releaseUploadBytes(self->mSessionId, reserved);
        }
        net::post(self->mWs.get_executor(), [self, upload, seq, added = std::move(added)] {
            if (!added)
                return self->sendError(
                    seq, ErrorCode::BadValue,
                    "the uploaded file is not a readable volume: " + added.message(), "file_name");
            spdlog::info("session {}: uploaded {} ({} bytes)", self->mSessionId,
                         upload->datasetId(), upload->total());
            protocol::UploadComplete complete;
            complete.seq = seq;
            complete.uploadId = upload->id();
            complete.dataset = added->info;
            self->sendMessage(complete);
        });
    });
}

}  // namespace obscura
