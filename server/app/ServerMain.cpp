// obscura-server: the render server (HTTP + WebSocket on one port).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "ServiceConfig.h"
#include "obscura/session/Server.h"

namespace {

// --config FILE: JSON with any of host, port, data, web_root, idle_ms,
// io_threads, device, gpu_memory_budget_mb, auth_token, upload_dir, lhist_cache_dir,
// lhist_cache_max_mb, max_background_jobs, max_queued_jobs, idle_timeout_s, tls_cert, tls_key,
// frame_timeout_ms, target_latency_ms,
// max_upload_bytes and a "limits" object (max_sessions, max_frames_in_flight,
// max_message_bytes, max_viewport, max_upload_bytes, max_upload_chunk_bytes, max_volume_bytes,
// idle_timeout_s, max_input_rate, max_input_burst), auth_token_file,
// allowed_origins, a "security" object (ServiceConfig.h), "pacs",
// "pacs_cache_dir" and "pacs_limits" (docs/pacs.md); flags override it.
// docs/server.md and docs/security.md list them all.
bool applyConfig(const std::string& path, obscura::ServerOptions& options) {
    std::ifstream in(path);
    if (!in) {
        std::fprintf(stderr, "obscura-server: cannot read --config %s\n", path.c_str());
        return false;
    }
    const auto json = nlohmann::json::parse(in, nullptr, false);
    if (json.is_discarded() || !json.is_object()) {
        std::fprintf(stderr, "obscura-server: --config %s is not a JSON object\n", path.c_str());
        return false;
    }
    try {
        options.host = json.value("host", options.host);
        options.port = json.value("port", options.port);
        if (json.contains("data")) options.dataDir = json.at("data").get<std::string>();
        if (json.contains("web_root")) options.webRoot = json.at("web_root").get<std::string>();
        options.render.idleMs = json.value("idle_ms", options.render.idleMs);
        options.render.encodeWorkers = json.value("encode_workers", options.render.encodeWorkers);
        options.render.interactiveBudgetMs =
            json.value("interactive_budget_ms", options.render.interactiveBudgetMs);
        if (options.render.interactiveBudgetMs < 1 || options.render.interactiveBudgetMs > 10000) {
            std::fprintf(stderr, "obscura-server: interactive_budget_ms must be 1 to 10000\n");
            return false;
        }
        options.render.sliceBudgetMs = json.value("slice_budget_ms", options.render.sliceBudgetMs);
        if (options.render.sliceBudgetMs < -1 || options.render.sliceBudgetMs > 10000) {
            std::fprintf(stderr,
                         "obscura-server: slice_budget_ms must be -1 (never slice), 0 (default) "
                         "or 1 to 10000\n");
            return false;
        }
        // Link adaptation (docs/streaming.md "Adaptation"); 0 turns it off.
        options.render.targetLatencyMs =
            json.value("target_latency_ms", options.render.targetLatencyMs);
        if (!(options.render.targetLatencyMs == 0.0 ||
              (options.render.targetLatencyMs >= 20.0 &&
               options.render.targetLatencyMs <= 10000.0))) {
            std::fprintf(stderr,
                         "obscura-server: target_latency_ms must be 0 (off) or 20 to 10000\n");
            return false;
        }
        if (options.render.encodeWorkers < 0 || options.render.encodeWorkers > 64) {
            std::fprintf(stderr, "obscura-server: encode_workers must be 0 (default) to 64\n");
            return false;
        }
        options.ioThreads = json.value("io_threads", options.ioThreads);
        options.render.egl.device = json.value("device", options.render.egl.device);
        options.authToken = json.value("auth_token", options.authToken);
        if (json.contains("auth_token_file")) {
            auto token = obscura::readTokenFile(json.at("auth_token_file").get<std::string>());
            if (!token) {
                std::fprintf(stderr, "obscura-server: %s\n", token.message().c_str());
                return false;
            }
            options.authToken = *token;
        }
        obscura::applyServiceConfig(json, options);
        if (auto budget = obscura::applyGpuBudgetConfig(json, options); !budget) {
            std::fprintf(stderr, "obscura-server: --config %s: %s\n", path.c_str(),
                         budget.message().c_str());
            return false;
        }
        if (auto video = obscura::applyVideoConfig(json, options); !video) {
            std::fprintf(stderr, "obscura-server: --config %s: %s\n", path.c_str(),
                         video.message().c_str());
            return false;
        }
        if (auto bricking = obscura::applyBrickingConfig(json, options); !bricking) {
            std::fprintf(stderr, "obscura-server: --config %s: %s\n", path.c_str(),
                         bricking.message().c_str());
            return false;
        }
        if (json.contains("tls_cert")) options.tlsCert = json.at("tls_cert").get<std::string>();
        if (json.contains("tls_key")) options.tlsKey = json.at("tls_key").get<std::string>();
        if (json.contains("upload_dir"))
            options.uploadDir = json.at("upload_dir").get<std::string>();
        if (json.contains("frame_timeout_ms")) {
            const auto ms = json.at("frame_timeout_ms").get<std::int64_t>();
            if (ms < 1 || ms > 600000) {
                std::fprintf(stderr, "obscura-server: frame_timeout_ms must be in 1..600000\n");
                return false;
            }
            options.render.renderLimits.frameTimeout = std::chrono::milliseconds(ms);
        }
        // Background jobs and the lhist disk cache (docs/server.md).
        auto& background = options.render.background;
        if (json.contains("lhist_cache_dir"))
            background.cacheDirectories["lhist"] = json.at("lhist_cache_dir").get<std::string>();
        background.jobs.workers = json.value("max_background_jobs", background.jobs.workers);
        background.jobs.maxQueued = json.value("max_queued_jobs", background.jobs.maxQueued);
        const std::uint64_t cacheMb =
            json.value("lhist_cache_max_mb", background.cacheMaxBytes >> 20);
        background.cacheMaxBytes = cacheMb << 20;
        if (background.jobs.workers < 1 || background.jobs.workers > 64 ||
            background.jobs.maxQueued > 1024 || cacheMb > (std::uint64_t{1} << 30)) {
            std::fprintf(stderr,
                         "obscura-server: --config %s: max_background_jobs must be 1..64, "
                         "max_queued_jobs 0..1024, lhist_cache_max_mb 0..2^30\n",
                         path.c_str());
            return false;
        }
        auto& limits = options.limits;
        limits.idleTimeoutSeconds = json.value("idle_timeout_s", limits.idleTimeoutSeconds);
        limits.maxUploadBytes = json.value("max_upload_bytes", limits.maxUploadBytes);
        if (json.contains("limits")) {
            const auto& l = json.at("limits");
            limits.maxSessions = l.value("max_sessions", limits.maxSessions);
            limits.maxFramesInFlight = l.value("max_frames_in_flight", limits.maxFramesInFlight);
            limits.maxViews =
                std::min<std::uint32_t>(l.value("max_views", limits.maxViews), 0xFFFF);
            limits.maxMessageBytes = l.value("max_message_bytes", limits.maxMessageBytes);
            limits.maxViewport = l.value("max_viewport", limits.maxViewport);
            limits.maxUploadBytes = l.value("max_upload_bytes", limits.maxUploadBytes);
            limits.maxUploadChunkBytes =
                l.value("max_upload_chunk_bytes", limits.maxUploadChunkBytes);
            limits.maxVolumeBytes = l.value("max_volume_bytes", limits.maxVolumeBytes);
            limits.idleTimeoutSeconds = l.value("idle_timeout_s", limits.idleTimeoutSeconds);
            limits.maxInputRate = l.value("max_input_rate", limits.maxInputRate);
            limits.maxInputBurst = l.value("max_input_burst", limits.maxInputBurst);
        }
        auto pacs = obscura::pacs::parsePacsConfig(json);
        if (!pacs) {
            std::fprintf(stderr, "obscura-server: --config %s: %s\n", path.c_str(),
                         pacs.message().c_str());
            return false;
        }
        options.pacs = std::move(*pacs);
    } catch (const nlohmann::json::exception& e) {
        std::fprintf(stderr, "obscura-server: --config %s: %s\n", path.c_str(), e.what());
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Obscura render server: WebSocket protocol, /health, /metrics, web client"};
    std::string config;
    std::string data;
    std::string host;
    int port = -1;
    std::string webRoot;
    std::string device;
    std::string portFile;
    int idleMs = -1;
    std::string logLevel = "info";
    std::string authToken;
    std::string authTokenFile;
    std::string uploadDir;
    std::string lhistCache;
    long long idleTimeout = -1;
    std::string tlsCert;
    std::string tlsKey;
    app.add_option("--config", config, "JSON configuration file");
    app.add_option("--data", data, "Directory of datasets (default: demo volumes only)");
    app.add_option("--host", host, "Address to bind (127.0.0.1)");
    app.add_option("--port", port, "TCP port (8080; 0 picks a free one)")
        ->check(CLI::Range(0, 65535));
    app.add_option("--web-root", webRoot, "Static files served over HTTP (client/web)");
    app.add_option("--device", device, "EGL device: auto, surfaceless or N");
    app.add_option("--port-file", portFile, "Write the bound port to this file (for tests)");
    app.add_option("--idle-ms", idleMs, "Idle time before the final frame (150)")
        ->check(CLI::Range(0, 60000));
    app.add_option("--log-level", logLevel, "trace, debug, info, warn, error");
    app.add_option("--auth-token", authToken,
                   "Require clients to authenticate with this token (or env OBSCURA_AUTH_TOKEN)");
    app.add_option("--auth-token-file", authTokenFile,
                   "Read the auth token from this file (mode 600; keeps it off the command line)");
    app.add_option("--tls-cert", tlsCert, "PEM certificate chain: serve HTTPS and WSS");
    app.add_option("--tls-key", tlsKey, "PEM private key of --tls-cert");
    app.add_option("--upload-dir", uploadDir,
                   "Directory for uploaded datasets (default: a temporary one per run)");
    app.add_option("--lhist-cache", lhistCache,
                   "Directory caching the lhist method's preprocessing (default "
                   "$XDG_CACHE_HOME/obscura/lhist or ~/.cache/obscura/lhist; 'none': do not "
                   "cache)");
    app.add_option("--idle-timeout", idleTimeout,
                   "Close sessions without input for this many seconds (300; 0: never)")
        ->check(CLI::Range(0LL, 4294967295LL));
    CLI11_PARSE(app, argc, argv);

    spdlog::set_level(spdlog::level::from_str(logLevel));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%t] %v");

    obscura::ServerOptions options;
    options.webRoot = OBSCURA_DEFAULT_WEB_ROOT;
    if (!config.empty() && !applyConfig(config, options)) return 2;
    if (!data.empty()) options.dataDir = data;
    if (!host.empty()) options.host = host;
    if (port >= 0) options.port = static_cast<std::uint16_t>(port);
    if (!webRoot.empty()) options.webRoot = webRoot;
    if (!device.empty()) options.render.egl.device = device;
    if (idleMs >= 0) options.render.idleMs = idleMs;
    if (const char* env = std::getenv("OBSCURA_AUTH_TOKEN"); env != nullptr && *env != '\0')
        options.authToken = env;
    if (!authToken.empty()) options.authToken = authToken;
    if (!authTokenFile.empty()) {
        auto token = obscura::readTokenFile(authTokenFile);
        if (!token) {
            std::fprintf(stderr, "obscura-server: %s\n", token.message().c_str());
            return 2;
        }
        options.authToken = *token;
    }
    if (!uploadDir.empty()) options.uploadDir = uploadDir;
    if (!lhistCache.empty())
        options.render.background.cacheDirectories["lhist"] =
            lhistCache == "none" ? std::filesystem::path() : std::filesystem::path(lhistCache);
    if (!tlsCert.empty()) options.tlsCert = tlsCert;
    if (!tlsKey.empty()) options.tlsKey = tlsKey;
    if (idleTimeout >= 0)
        options.limits.idleTimeoutSeconds = static_cast<std::uint32_t>(idleTimeout);
    if (options.limits.maxVolumeBytes == 0) {
        std::fprintf(stderr, "obscura-server: max_volume_bytes must be >= 1\n");
        return 2;
    }
    if (options.limits.maxSessions == 0 || options.limits.maxFramesInFlight == 0) {
        std::fprintf(stderr,
                     "obscura-server: max_sessions and max_frames_in_flight must be >= 1\n");
        return 2;
    }
    if (!options.dataDir.empty() && !std::filesystem::is_directory(options.dataDir)) {
        std::fprintf(stderr, "obscura-server: --data %s is not a directory\n",
                     options.dataDir.string().c_str());
        return 2;
    }

    obscura::Server server(options);
    if (obscura::Status st = server.start(); !st) {
        spdlog::error("{}", st.message());
        return 1;
    }
    if (!portFile.empty()) {
        // Written to a temporary name and renamed, so a reader never sees half.
        const std::string tmp = portFile + ".tmp";
        std::ofstream(tmp) << server.port() << "\n";
        std::filesystem::rename(tmp, portFile);
    }
    std::printf("obscura-server listening on %s://%s:%u/\n", server.tls() ? "https" : "http",
                options.host.c_str(), static_cast<unsigned>(server.port()));
    std::fflush(stdout);
    server.run();
    spdlog::info("stopped");
    return 0;
}
