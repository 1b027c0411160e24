// Shared sessions (PROTOCOL.md "Shared sessions"): an owner creates and
// revokes share tokens; a session without a dataset joins another with one
// and from then on only watches it.
#include <algorithm>

#include <spdlog/spdlog.h>

#include "obscura/session/Session.h"

namespace obscura {

using protocol::ErrorCode;

void Session::on(std::uint32_t, const protocol::JoinSession& m) {
    if (mHasDataset)
        return sendError(m.seq, ErrorCode::BadState,
                         "a session with a dataset cannot join another");
    // One answer for a wrong token and a session that is gone: nothing
    // tells a guesser whether a token was ever live.
    const auto owner = mContext.shares.sessionOf(m.shareToken);
    if (!owner || *owner == mSessionId)
        return sendError(m.seq, ErrorCode::NotFound, "no live share token like that",
                         "share_token");
    // A viewer decodes h264 only if its own hello listed it.
    const bool video = std::find(mClientEncodings.begin(), mClientEncodings.end(),
                                 protocol::Encoding::H264) != mClientEncodings.end();
    auto joined = mContext.renderService.addViewer(
        *owner, mClientId, mContext.limits.maxViewersPerSession, m.shareToken, video);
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

void Session::on(std::uint32_t, const protocol::CreateShare& m) {
    auto token = mContext.shares.create(mSessionId, mContext.service.maxSharesPerSession);
    if (!token) return sendError(m.seq, ErrorCode::TooLarge, token.message());
    spdlog::info("session {}: share token created", mSessionId);
    sendMessage(protocol::ShareCreated{m.seq, *token});
}

void Session::on(std::uint32_t, const protocol::RevokeShare& m) {
    if (!mContext.shares.revoke(m.shareToken, mSessionId))
        return sendError(m.seq, ErrorCode::NotFound,
                         "no live share token of this session like that", "share_token");
    const std::uint32_t closed = mContext.renderService.revokeShare(mClientId, m.shareToken);
    spdlog::info("session {}: share token revoked, {} viewer(s) closed", mSessionId, closed);
    sendMessage(protocol::ShareRevoked{m.seq, m.shareToken, closed});
}

}  // namespace obscura
