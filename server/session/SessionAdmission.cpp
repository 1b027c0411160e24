// Who may talk to the server: the session slots, the token, the viewer's
// narrow role, and the deadlines that close connections that never finish
// greeting or go quiet.
#include <openssl/crypto.h>
#include <spdlog/spdlog.h>

#include "obscura/session/Session.h"

namespace obscura {

using protocol::ErrorCode;
using CloseCode = Connection::CloseCode;

bool Session::admit() {
    if (mRegistered) return true;
    auto connection = mConnection.lock();
    if (!connection) return false;
    // Take a slot atomically: two connections racing for the last one must
    // not both get it.
    auto& sessions = mContext.metrics.sessions;
    auto current = sessions.load();
    do {
        if (current >= static_cast<decltype(current)>(mContext.limits.maxSessions)) {
            sendError(std::nullopt, ErrorCode::TooLarge,
                      "server full: max_sessions (" + std::to_string(mContext.limits.maxSessions) +
                          ") sessions are open");
            closeWith(CloseCode::try_again_later, "server_full");
            return false;
        }
    } while (!sessions.compare_exchange_weak(current, current + 1));
    mPending = false;
    --mContext.metrics.connectionsPending;
    connection->cancelTimer(Connection::Timer::Deadline);
    ++mContext.metrics.sessionsTotal;
    mClientId = mContext.renderService.addClient(weak_from_this());
    mRegistered = true;
    spdlog::info("session {} ({}) admitted", mSessionId, mPeer);
    armIdleTimer();
    return true;
}

void Session::armAdmissionDeadline() {
    auto connection = mConnection.lock();
    if (!connection) return;
    connection->armTimer(
        Connection::Timer::Deadline, std::chrono::seconds(mContext.service.authTimeoutSeconds),
        [weak = weak_from_this()] {
            auto self = weak.lock();
            if (!self) return;
            ++self->mContext.metrics.authTimeouts;
            spdlog::info("session {} ({}): auth_timeout", self->mSessionId, self->mPeer);
            self->closeWith(CloseCode::policy_error, "auth_timeout");
        });
}

void Session::armIdleTimer() {
    const std::uint32_t seconds = mContext.limits.idleTimeoutSeconds;
    auto connection = mConnection.lock();
    if (seconds == 0 || !connection) return;
    connection->armTimer(
        Connection::Timer::Idle, std::chrono::seconds(seconds), [weak = weak_from_this()] {
            auto self = weak.lock();
            if (!self) return;
            spdlog::info("session {} ({}): idle timeout", self->mSessionId, self->mPeer);
            self->closeWith(CloseCode::normal, "idle_timeout");
        });
}

bool Session::refuseUnauthorized(const protocol::ClientMessage& message) {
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

bool Session::refuseIfViewer(const protocol::ClientMessage& message) {
    if (!mViewer) return false;
    const bool allowed = std::holds_alternative<protocol::FrameAck>(message) ||
                         std::holds_alternative<protocol::GetStats>(message) ||
                         std::holds_alternative<protocol::ClientBye>(message);
    if (allowed) return false;
    sendError(protocol::seqOf(message), ErrorCode::BadState,
              "a viewer may only send frame_ack, get_stats and bye");
    return true;
}

void Session::on(std::uint32_t, const protocol::Auth& m) {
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
        if (mAuthFailures >= 3) closeWith(CloseCode::policy_error, "unauthorized");
        return;
    }
    mAuthorized = true;
    if (!admit()) return;
    protocol::AuthOk ok;
    ok.seq = m.seq;
    sendMessage(ok);
}

}  // namespace obscura
