#include "obscura/session/Session.h"

#include <chrono>
#include <utility>

#include <spdlog/spdlog.h>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"
#include "obscura/session/RandomToken.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;
using CloseCode = Connection::CloseCode;

namespace {

std::uint64_t nowUs() {
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                          std::chrono::steady_clock::now().time_since_epoch())
                                          .count());
}

}  // namespace

Session::Session(const std::shared_ptr<Connection>& connection, SessionContext& context)
    : mConnection(connection),
      mExecutor(connection->executor()),
      mContext(context),
      // Unguessable: a session id names a session in logs and
      // session_joined, but never grants access (viewers need a share token).
      mSessionId(randomToken()),
      mPeer(connection->peer()),
      mAuthorized(context.authToken.empty()),
      mRate(context.limits) {
    connection->setLogName(mSessionId);
}

Session::~Session() {
    // Its pyramid build stops unless another session waits for it too.
    leavePyramid();                                   // PyramidHandlers.cpp
    mContext.catalog.stopWatchingPyramid(mClientId);  // also a job not yet waited for
    mContext.catalog.pyramidJobs().releaseAll(mClientId);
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

// --- Connection events -----------------------------------------------------

void Session::onOpen() {
    if (mContext.shuttingDown) return closeWith(CloseCode::going_away, "shutdown");
    // No slot yet: slots count only sessions that finished hello (and auth),
    // so sockets that never do cannot lock everyone out. They get
    // auth_timeout_s to finish.
    mPending = true;
    ++mContext.metrics.connectionsPending;
    armAdmissionDeadline();
}

void Session::onText(std::string_view text) {
    if (!admitInputRate()) return;
    try {
        handleText(text);
    } catch (const std::exception& e) {
        spdlog::error("session {}: {}", mSessionId, e.what());
        sendError(std::nullopt, ErrorCode::Internal, "internal error");
    }
}

void Session::onBinary(std::span<const std::uint8_t> bytes) {
    if (!admitInputRate()) return;
    handleBinary(bytes);
}

void Session::onMessageTooBig() {
    sendError(std::nullopt, ErrorCode::TooLarge, "message over max_message_bytes");
    closeWith(CloseCode::too_big, "message too large");
}

// The slot is the frame id: the render service's window.
void Session::onFrameDropped(FrameSlot slot) {
    if (slot & ANNOTATED_COPY_SLOT) return;  // holds no window slot
    releaseFrame(static_cast<std::uint32_t>(slot & 0xFFFFFFFFu),
                 static_cast<std::uint16_t>(slot >> 32));
}

void Session::onClosed() {
    mClosing = true;
    mContext.shares.removeSession(mSessionId);
    mUpload.reset();
}

// --- The input path ----------------------------------------------------------

bool Session::admitInputRate() {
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
        closeWith(CloseCode::policy_error, "input rate limit exceeded");
    return false;
}

void Session::handleText(std::string_view text) {
    auto decoded = protocol::decodeClientMessage(text, mContext.limits);
    if (!decoded) {
        ++mContext.metrics.inputErrors;
        sendMessage(protocol::toErrorMessage(decoded.error()));
        if (!mGreeted) closeWith(CloseCode::policy_error, "expected hello");
        return;
    }
    acceptInput(decoded->message);
}

void Session::handleBinary(std::span<const std::uint8_t> bytes) {
    const bool upload = bytes.size() >= protocol::UPLOAD_CHUNK_MAGIC.size() &&
                        std::equal(protocol::UPLOAD_CHUNK_MAGIC.begin(),
                                   protocol::UPLOAD_CHUNK_MAGIC.end(), bytes.begin());
    if (!upload) {
        // The only binary input is an OBSU upload chunk.
        ++mContext.metrics.inputErrors;
        return closeWith(CloseCode::policy_error, "binary message is not OBSU");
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

void Session::acceptInput(const protocol::ClientMessage& message) {
    const std::uint32_t seq = protocol::seqOf(message);
    if (auto ok = mSeq.accept(seq); !ok) {
        ++mContext.metrics.inputErrors;
        return sendError(seq, ok.error().code, ok.error().message, ok.error().field);
    }
    if (!mGreeted && !std::holds_alternative<protocol::Hello>(message)) {
        sendError(seq, ErrorCode::BadState, "the first message must be hello");
        return closeWith(CloseCode::policy_error, "expected hello");
    }
    if (refuseUnauthorized(message)) return;
    mLastSeq = seq;
    if (mRegistered) armIdleTimer();
    handleMessage(message);
}

void Session::handleMessage(const protocol::ClientMessage& message) {
    const std::uint32_t seq = protocol::seqOf(message);
    if (refuseIfViewer(message)) return;
    // The handler table: the overload of on() for the message's type.
    std::visit([&](const auto& m) { on(seq, m); }, message);
}

// --- Sending and closing -----------------------------------------------------

void Session::sendMessage(const protocol::ServerMessage& message) {
    auto connection = mConnection.lock();
    if (!connection) return;
    connection->sendText(
        std::make_shared<const std::string>(protocol::encodeServerMessage(message)));
}

void Session::sendError(std::optional<std::uint32_t> seq, ErrorCode code, std::string message,
                        std::string field) {
    protocol::ErrorMessage error;
    error.seq = seq;
    error.code = code;
    error.message = std::move(message);
    error.field = std::move(field);
    sendMessage(error);
}

bool Session::closing() const {
    auto connection = mConnection.lock();
    return mClosing || !connection || connection->closing();
}

void Session::closeWith(CloseCode code, std::string reason) {
    auto connection = mConnection.lock();
    if (!connection || connection->closing()) return;
    // The close frame carries the same reason as the bye; queued replies and
    // frames (and the bye) go out first.
    if (code == CloseCode::normal || code == CloseCode::going_away) {
        protocol::ServerBye bye;
        bye.reason = reason;
        sendMessage(bye);
    }
    connection->close(code, std::move(reason));
}

void Session::shutdown(std::string reason) {
    net::dispatch(mExecutor, [self = shared_from_this(), reason = std::move(reason)] {
        self->closeWith(CloseCode::going_away, reason);
    });
}

}  // namespace obscura
