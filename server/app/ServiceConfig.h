#pragma once
// The security keys of obscura-server's --config (docs/security.md): the
// "security" object (ServiceLimits) and auth_token_file. Kept apart from the
// rendering and protocol keys so the defences read as one list.
#include <string>

#include <nlohmann/json.hpp>

#include "obscura/session/Server.h"

namespace obscura {

// Applies `config`'s security keys to `options`; throws
// nlohmann::json::exception on a value of the wrong type.
void applyServiceConfig(const nlohmann::json& config, ServerOptions& options);

// Applies gpu_memory_budget_mb (the structure cache's budget, LRU eviction
// above it; docs/large-volumes.md) to `options`. Fails on a value outside
// 16..1048576 or of the wrong type.
Status applyGpuBudgetConfig(const nlohmann::json& config, ServerOptions& options);

// Applies the H.264 encoder keys (video_bitrate_kbps, video_max_bitrate_kbps,
// video_keyframe_interval, video_crf, video_preset, video_encoder;
// docs/server.md) to options.render.video. Fails, naming the key and its
// range, on a value of the wrong type or outside its range, and leaves
// `options` unchanged then.
Status applyVideoConfig(const nlohmann::json& config, ServerOptions& options);

// Applies bricked_threshold_mb (0..1048576, default 1024; 0: never) and
// pyramid_cache_dir: data files above the threshold, or larger than the GPU
// budget, open bricked (docs/large-volumes.md). Fails on a bad value.
Status applyBrickingConfig(const nlohmann::json& config, ServerOptions& options);

// The token in `path`: its first line without surrounding white space. The
// file keeps the token off command lines and environments (visible in
// /proc). Refuses an empty token, and a file others can read (a warning
// names the mode to set).
Result<std::string> readTokenFile(const std::string& path);

}  // namespace obscura
