#pragma once
// The server's defences against hostile or broken clients that are not part
// of the wire protocol's Limits (those are announced in `welcome`): who may
// connect, how long a connection may stay unauthenticated, how much a slow
// reader may make the server hold, and how much uploads may take. Every
// default is listed with what it protects in docs/security.md.
#include <cstdint>
#include <string>
#include <vector>

namespace obscura {

struct ServiceLimits {
    // Origins (scheme://host[:port]) whose pages may open a WebSocket. Empty:
    // only the server's own origin (the request's Host). "*": any origin.
    // A request without Origin (CLI, native client) is always allowed.
    std::vector<std::string> allowedOrigins;
    // A connection must finish hello (and auth when a token is set) within
    // this time, or it is closed.
    std::uint32_t authTimeoutSeconds = 10;
    // Open TCP connections (HTTP and WebSocket) in all and per client address.
    std::uint32_t maxConnections = 256;
    std::uint32_t maxConnectionsPerAddress = 16;
    // Bytes a connection may have waiting to be sent. Over it, frames waiting
    // behind the one being written are dropped (replies never are); replies
    // alone over it close the connection.
    std::uint64_t maxSendQueueBytes = std::uint64_t{64} << 20;
    // An HTTP request (headers and body) must arrive within this time.
    std::uint32_t httpRequestTimeoutSeconds = 10;
    // /metrics needs "Authorization: Bearer <auth_token>" when a token is set.
    bool metricsRequireToken = false;
    // Upload quotas: bytes a session may hold in uploads, bytes all sessions
    // may hold, and how long an upload lives after it arrived (its session
    // ending removes it too).
    std::uint64_t uploadQuotaSessionBytes = std::uint64_t{2} << 30;
    std::uint64_t uploadQuotaTotalBytes = std::uint64_t{8} << 30;
    std::uint32_t uploadTtlSeconds = 3600;
    // Live share tokens per session (create_share).
    std::uint32_t maxSharesPerSession = 8;
    // Pixels of one still or screenshot (its viewport); a larger one is
    // refused with too_large. A session has one still waiting at most.
    std::uint64_t maxStillPixels = std::uint64_t{8192} * 8192;
    // Slice views (set_view, docs/mpr.md): pixels per side, samples along a
    // slab's normal, and pixels x slab samples of one slice (about 20 ns of
    // CPU each: 2^25 is under a second).
    std::uint32_t maxSliceSidePx = 4096;
    std::uint32_t maxSlabSamples = 512;
    std::uint64_t maxSliceSamples = std::uint64_t{1} << 25;
};

}  // namespace obscura
