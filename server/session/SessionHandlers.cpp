// The session's handlers for connection-level messages: hello, frame_ack,
// stats, cancel and bye. Each feature's handlers live in its own file.
#include <algorithm>

#include <spdlog/spdlog.h>

#include "obscura/protocol/Handshake.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/session/Session.h"
#include "obscura/util/BrickStreamStats.h"
#include "obscura/util/StructureCacheStats.h"

namespace obscura {

namespace {

// The structure cache's snapshot as get_stats carries it (kinds by name,
// as the cache's map already orders them).
protocol::StructureStats structureStats(const StructureCacheStats& s) {
    protocol::StructureStats out{s.budgetBytes, s.residentBytes, {}, s.hits, s.misses, s.evictions};
    for (const auto& [kind, bytes] : s.residentBytesByKind) {
        if (out.kinds.size() >= protocol::MAX_STRUCTURE_KINDS) break;
        out.kinds.push_back({kind, bytes});
    }
    return out;
}

}  // namespace

using CloseCode = Connection::CloseCode;
using protocol::ErrorCode;

void Session::on(std::uint32_t seq, const protocol::Hello& m) {
    if (mGreeted) return sendError(seq, ErrorCode::BadState, "hello sent twice");
    protocol::Capabilities caps;
    caps.methods = mContext.renderService.methods();
    caps.limits = mContext.limits;
    caps.encodings = serverEncodings();
    caps.features.push_back("upload");
    caps.features.push_back("pick");
    caps.features.push_back("shared_sessions");
    caps.features.push_back("presets");  // list_presets
    caps.features.push_back("views");
    caps.features.push_back("measure");
    if (mContext.pacs)
        for (std::string& f : mContext.pacs->features()) caps.features.push_back(f);
    auto welcome = protocol::makeWelcome(m, caps, mSessionId, "obscura-server");
    if (welcome) welcome->authRequired = !mContext.authToken.empty();
    if (!welcome) {
        sendError(seq, welcome.error().code, welcome.error().message, welcome.error().field);
        return closeWith(CloseCode::policy_error, "unsupported version");
    }
    // Without a token, hello is all it takes to be admitted.
    if (mAuthorized && !admit()) return;
    mGreeted = true;
    mViewsEnabled =
        std::find(m.capabilities.begin(), m.capabilities.end(), "views") != m.capabilities.end();
    mSliceViews = SliceViewSet(sliceViewLimits());
    mClientEncodings = m.encodings;
    spdlog::info("session {}: hello from '{}'", mSessionId, protocol::clipForEcho(m.client, 64));
    sendMessage(*welcome);
}

void Session::on(std::uint32_t seq, const protocol::FrameAck& m) {
    if (m.viewId != 0) return ackSliceFrame(seq, m.viewId, m.frameId);  // ViewHandlers.cpp
    clientAck(seq, m);
}

void Session::on(std::uint32_t seq, const protocol::GetStats&) {
    const ServerMetrics& x = mContext.metrics;
    protocol::Stats stats;
    stats.seq = seq;
    stats.framesRendered = x.framesRendered;
    stats.framesSent = x.framesSent;
    stats.framesDropped = x.framesDropped;
    stats.bytesSent = x.bytesSent;
    const auto rc = x.renderTime.count.load();
    const auto ec = x.encodeTime.count.load();
    stats.renderUs = rc ? static_cast<std::uint32_t>(x.renderTime.sumUs.load() / rc) : 0u;
    stats.encodeUs = ec ? static_cast<std::uint32_t>(x.encodeTime.sumUs.load() / ec) : 0u;
    stats.gpuMemoryBytes = x.gpuMemoryBytes;
    stats.sessions = static_cast<std::uint32_t>(x.sessions.load());
    stats.session = mContext.renderService.sessionStats(mClientId);
    // Bricked volumes (docs/large-volumes.md "Statistics"), once one is drawn.
    if (const auto b = BrickStreamStats::process().snapshot(); b.drawn)
        stats.bricks = protocol::BrickStats{b.residentBytes, b.streamedTotal, b.streamedPerSecond,
                                            b.hitRate(), b.cpuHitRate()};
    stats.structures = structureStats(x.structureCache.snapshot());
    sendMessage(stats);
}

void Session::on(std::uint32_t seq, const protocol::CancelTask& m) {
    if (mUpload && mUpload->id() == m.taskId) {
        // Cancelling an upload in progress frees its quota at once.
        abandonUpload();
        return;
    }
    if (mContext.renderService.cancelTask(mClientId, m.taskId) || cancelPacsTask(m.taskId) ||
        cancelPyramidTask(m.taskId))
        return;
    sendError(seq, ErrorCode::NotFound,
              "no running task " + std::to_string(m.taskId) + " for this session", "task_id");
}

void Session::on(std::uint32_t, const protocol::ClientBye&) {
    closeWith(CloseCode::normal, "client_bye");
}

}  // namespace obscura
