#include "ServiceConfig.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <string_view>

namespace obscura {

void applyServiceConfig(const nlohmann::json& config, ServerOptions& options) {
    ServiceLimits& s = options.service;
    if (config.contains("allowed_origins"))
        s.allowedOrigins = config.at("allowed_origins").get<std::vector<std::string>>();
    s.metricsRequireToken = config.value("metrics_require_token", s.metricsRequireToken);
    if (!config.contains("security")) return;
    const auto& j = config.at("security");
    if (j.contains("allowed_origins"))
        s.allowedOrigins = j.at("allowed_origins").get<std::vector<std::string>>();
    s.authTimeoutSeconds = j.value("auth_timeout_s", s.authTimeoutSeconds);
    s.maxConnections = j.value("max_connections", s.maxConnections);
    s.maxConnectionsPerAddress = j.value("max_connections_per_address", s.maxConnectionsPerAddress);
    s.maxSendQueueBytes = j.value("max_send_queue_bytes", s.maxSendQueueBytes);
    s.httpRequestTimeoutSeconds = j.value("http_request_timeout_s", s.httpRequestTimeoutSeconds);
    s.metricsRequireToken = j.value("metrics_require_token", s.metricsRequireToken);
    s.uploadQuotaSessionBytes = j.value("upload_quota_session_bytes", s.uploadQuotaSessionBytes);
    s.uploadQuotaTotalBytes = j.value("upload_quota_total_bytes", s.uploadQuotaTotalBytes);
    s.uploadTtlSeconds = j.value("upload_ttl_s", s.uploadTtlSeconds);
    s.maxSharesPerSession = j.value("max_shares_per_session", s.maxSharesPerSession);
    s.maxStillPixels = j.value("max_still_pixels", s.maxStillPixels);
    options.render.maxPixelSamplesPerSecond =
        j.value("max_pixel_samples_per_s", options.render.maxPixelSamplesPerSecond);
    s.maxSliceSidePx = j.value("max_slice_side_px", s.maxSliceSidePx);
    s.maxSlabSamples = j.value("max_slab_samples", s.maxSlabSamples);
    s.maxSliceSamples = j.value("max_slice_samples", s.maxSliceSamples);
}

Status applyGpuBudgetConfig(const nlohmann::json& config, ServerOptions& options) {
    if (!config.contains("gpu_memory_budget_mb")) return {};
    const auto& value = config.at("gpu_memory_budget_mb");
    constexpr std::uint64_t MIN_MB = 16;
    constexpr std::uint64_t MAX_MB = std::uint64_t{1} << 20;  // 1 TiB
    if (!value.is_number_unsigned() || value.get<std::uint64_t>() < MIN_MB ||
        value.get<std::uint64_t>() > MAX_MB)
        return makeError("gpu_memory_budget_mb must be an integer in 16..1048576");
    options.render.cacheBudgetBytes = static_cast<std::size_t>(value.get<std::uint64_t>() << 20);
    return {};
}

namespace {

// An integer key in [lo, hi] (or 0 where `zeroMeansAuto`): booleans,
// fractions, strings and huge numbers are refused, not coerced.
Status readInt(const nlohmann::json& config, const char* key, int lo, int hi, bool zeroMeansAuto,
               int& out) {
    if (!config.contains(key)) return {};
    const auto& v = config.at(key);
    const bool integer = v.is_number_integer();
    const std::int64_t n = integer ? v.get<std::int64_t>() : 0;
    if (!integer || !((n >= lo && n <= hi) || (zeroMeansAuto && n == 0)))
        return makeError(std::string(key) + " must be an integer in " + std::to_string(lo) + ".." +
                         std::to_string(hi) + (zeroMeansAuto ? " (or 0: automatic)" : ""));
    out = static_cast<int>(n);
    return {};
}

// One of `choices`.
template <std::size_t N>
Status readChoice(const nlohmann::json& config, const char* key,
                  const std::array<std::string_view, N>& choices, std::string& out) {
    if (!config.contains(key)) return {};
    const auto& v = config.at(key);
    const bool known = v.is_string() && std::find(choices.begin(), choices.end(),
                                                  v.get<std::string>()) != choices.end();
    if (!known) {
        std::string list;
        for (auto c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
        return makeError(std::string(key) + " must be one of " + list);
    }
    out = v.get<std::string>();
    return {};
}

// libx264's presets fast enough for interactive frames; slower ones take
// hundreds of milliseconds a frame at 1080p on the CPU.
constexpr std::array<std::string_view, 6> VIDEO_PRESETS = {"ultrafast", "superfast", "veryfast",
                                                           "faster",    "fast",      "medium"};
constexpr std::array<std::string_view, 3> VIDEO_ENCODERS = {"auto", "libx264", "h264_nvenc"};

}  // namespace

Status applyVideoConfig(const nlohmann::json& config, ServerOptions& options) {
    VideoSettings v = options.render.video;
    for (Status step :
         {readInt(config, "video_bitrate_kbps", 100, 200000, true, v.bitrateKbps),
          readInt(config, "video_max_bitrate_kbps", 100, 400000, true, v.maxBitrateKbps),
          readInt(config, "video_keyframe_interval", 1, 3600, false, v.keyframeInterval),
          readInt(config, "video_crf", 0, 51, false, v.crf),
          readChoice(config, "video_preset", VIDEO_PRESETS, v.preset),
          readChoice(config, "video_encoder", VIDEO_ENCODERS, v.codec)})
        if (!step) return step;
    if (v.bitrateKbps > 0 && v.maxBitrateKbps > 0 && v.bitrateKbps > v.maxBitrateKbps)
        return makeError("video_bitrate_kbps (" + std::to_string(v.bitrateKbps) +
                         ") must not exceed video_max_bitrate_kbps (" +
                         std::to_string(v.maxBitrateKbps) + ")");
    options.render.video = std::move(v);
    return {};
}

Status applyBrickingConfig(const nlohmann::json& config, ServerOptions& options) {
    std::uint64_t mb = 1024;
    if (config.contains("bricked_threshold_mb")) {
        const auto& value = config.at("bricked_threshold_mb");
        if (!value.is_number_unsigned() || value.get<std::uint64_t>() > (std::uint64_t{1} << 20))
            return makeError("bricked_threshold_mb must be an integer in 0..1048576");
        mb = value.get<std::uint64_t>();
    }
    options.bricking.thresholdBytes = mb << 20;
    if (config.contains("pyramid_cache_dir")) {
        const auto& value = config.at("pyramid_cache_dir");
        if (!value.is_string()) return makeError("pyramid_cache_dir must be a path");
        options.bricking.cacheDir = value.get<std::string>();
    }
    return {};
}

Result<std::string> readTokenFile(const std::string& path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::is_regular_file(status))
        return makeError("auth_token_file " + path + " is not a readable file");
    using std::filesystem::perms;
    if ((status.permissions() & (perms::group_read | perms::others_read)) != perms::none)
        return makeError("auth_token_file " + path +
                         " is readable by group or others; chmod 600 it");
    std::ifstream in(path);
    std::string token;
    std::getline(in, token);
    const auto first = token.find_first_not_of(" \t\r");
    const auto last = token.find_last_not_of(" \t\r");
    token = first == std::string::npos ? "" : token.substr(first, last - first + 1);
    if (token.empty()) return makeError("auth_token_file " + path + " holds no token");
    return token;
}

}  // namespace obscura
