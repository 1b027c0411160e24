#include "obscura/net/ServerMetrics.h"

#include <sstream>

namespace obscura {

std::string ServerMetrics::prometheusText() const {
    std::ostringstream out;
    auto gauge = [&](const char* name, const char* help, const char* type, std::uint64_t value) {
        out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
            << name << ' ' << value << '\n';
    };
    auto summary = [&](const char* name, const char* help, const DurationSummary& s) {
        out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " summary\n"
            << name << "_sum " << static_cast<double>(s.sumUs.load()) / 1000.0 << '\n'
            << name << "_count " << s.count.load() << '\n';
    };
    gauge("obscura_sessions", "Open WebSocket sessions.", "gauge", sessions);
    gauge("obscura_sessions_total", "WebSocket sessions accepted.", "counter", sessionsTotal);
    gauge("obscura_frames_rendered_total", "Frames rendered.", "counter", framesRendered);
    gauge("obscura_frames_sent_total", "Frames written to clients.", "counter", framesSent);
    gauge("obscura_bytes_sent_total", "WebSocket bytes written to clients.", "counter", bytesSent);
    gauge("obscura_frames_dropped_total",
          "States not rendered at once because a client's frame window was full.", "counter",
          framesDropped);
    gauge("obscura_input_errors_total", "Client messages refused.", "counter", inputErrors);
    gauge("obscura_connections_refused_total", "TCP connections closed at accept by a cap.",
          "counter", connectionsRefused);
    gauge("obscura_connections_pending", "WebSocket connections that have not finished hello/auth.",
          "gauge", connectionsPending);
    gauge("obscura_auth_timeouts_total", "Connections closed for not finishing hello/auth in time.",
          "counter", authTimeouts);
    gauge("obscura_origins_refused_total", "WebSocket upgrades refused for their Origin.",
          "counter", originsRefused);
    gauge("obscura_frames_dropped_send_queue_total",
          "Frames dropped because a client's send queue was over its byte cap.", "counter",
          framesDroppedQueue);
    gauge("obscura_input_rate_limited_total", "Client messages refused by the rate limiter.",
          "counter", inputRateLimited);
    gauge("obscura_gpu_structure_bytes", "GPU memory of cached structures.", "gauge",
          gpuMemoryBytes);
    gauge("obscura_background_jobs_queued", "Background jobs waiting for a worker.", "gauge",
          backgroundJobsQueued);
    gauge("obscura_background_jobs_running", "Background jobs running.", "gauge",
          backgroundJobsRunning);
    summary("obscura_render_ms", "Render time per frame, milliseconds.", renderTime);
    summary("obscura_encode_ms", "Encode time per frame, milliseconds.", encodeTime);
    out << structureCache.prometheusText();
    return out.str();
}

}  // namespace obscura
