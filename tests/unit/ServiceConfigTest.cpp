#include "ServiceConfig.h"

#include <gtest/gtest.h>

#include "obscura/net/ServerMetrics.h"

namespace obscura {
namespace {

TEST(ServiceConfig, GpuMemoryBudgetSetsTheCacheBudget) {
    ServerOptions options;
    const auto config = nlohmann::json::parse(R"({"gpu_memory_budget_mb": 2048})");
    ASSERT_TRUE(applyGpuBudgetConfig(config, options));
    EXPECT_EQ(options.render.cacheBudgetBytes, std::size_t{2048} << 20);
}

TEST(ServiceConfig, BrickingThresholdAndCacheDirectory) {
    ServerOptions options;
    ASSERT_TRUE(applyBrickingConfig(nlohmann::json::object(), options));
    EXPECT_EQ(options.bricking.thresholdBytes, std::uint64_t{1024} << 20);
    const auto config =
        nlohmann::json::parse(R"({"bricked_threshold_mb": 64, "pyramid_cache_dir": "/var/p"})");
    ASSERT_TRUE(applyBrickingConfig(config, options));
    EXPECT_EQ(options.bricking.thresholdBytes, std::uint64_t{64} << 20);
    EXPECT_EQ(options.bricking.cacheDir, "/var/p");
    for (const char* text : {R"({"bricked_threshold_mb": -1})", R"({"bricked_threshold_mb": "5"})",
                             R"({"bricked_threshold_mb": 1048577})", R"({"pyramid_cache_dir": 5})"})
        EXPECT_FALSE(applyBrickingConfig(nlohmann::json::parse(text), options)) << text;
}

TEST(ServiceConfig, GpuMemoryBudgetAbsentKeepsTheDefault) {
    ServerOptions options;
    const std::size_t before = options.render.cacheBudgetBytes;
    ASSERT_TRUE(applyGpuBudgetConfig(nlohmann::json::object(), options));
    EXPECT_EQ(options.render.cacheBudgetBytes, before);
}

TEST(ServiceConfig, GpuMemoryBudgetRefusesHostileValues) {
    for (const char* text :
         {R"({"gpu_memory_budget_mb": 0})", R"({"gpu_memory_budget_mb": -5})",
          R"({"gpu_memory_budget_mb": "2048"})", R"({"gpu_memory_budget_mb": 1.5})",
          R"({"gpu_memory_budget_mb": 18446744073709551615})"}) {
        ServerOptions options;
        const std::size_t before = options.render.cacheBudgetBytes;
        EXPECT_FALSE(applyGpuBudgetConfig(nlohmann::json::parse(text), options)) << text;
        EXPECT_EQ(options.render.cacheBudgetBytes, before) << text;
    }
}

TEST(ServiceConfig, VideoKeysSetTheEncoderSettings) {
    ServerOptions options;
    const auto config = nlohmann::json::parse(R"({"video_bitrate_kbps": 4000,
        "video_max_bitrate_kbps": 8000, "video_keyframe_interval": 60, "video_crf": 20,
        "video_preset": "ultrafast", "video_encoder": "libx264"})");
    ASSERT_TRUE(applyVideoConfig(config, options));
    const VideoSettings& v = options.render.video;
    EXPECT_EQ(v.bitrateKbps, 4000);
    EXPECT_EQ(v.maxBitrateKbps, 8000);
    EXPECT_EQ(v.keyframeInterval, 60);
    EXPECT_EQ(v.crf, 20);
    EXPECT_EQ(v.preset, "ultrafast");
    EXPECT_EQ(v.codec, "libx264");
}

TEST(ServiceConfig, VideoKeysAbsentKeepTheDefaults) {
    ServerOptions options;
    ASSERT_TRUE(applyVideoConfig(nlohmann::json::object(), options));
    const VideoSettings defaults;
    const VideoSettings& v = options.render.video;
    EXPECT_EQ(v.bitrateKbps, 0);  // CRF under the automatic cap
    EXPECT_EQ(v.maxBitrateKbps, defaults.maxBitrateKbps);
    EXPECT_EQ(v.keyframeInterval, 300);
    EXPECT_EQ(v.crf, 23);
    EXPECT_EQ(v.preset, "veryfast");
    EXPECT_EQ(v.codec, "auto");
}

// Each hostile value fails with an error naming its key, and nothing of the
// config is applied.
TEST(ServiceConfig, VideoKeysRefuseHostileValuesNamingTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"video_bitrate_kbps": -1})", "video_bitrate_kbps must be an integer in 100..200000"},
        {R"({"video_bitrate_kbps": 50})", "video_bitrate_kbps"},
        {R"({"video_bitrate_kbps": 1e12})", "video_bitrate_kbps"},
        {R"({"video_bitrate_kbps": 18446744073709551615})", "video_bitrate_kbps"},
        {R"({"video_bitrate_kbps": "4000"})", "video_bitrate_kbps"},
        {R"({"video_bitrate_kbps": true})", "video_bitrate_kbps"},
        {R"({"video_max_bitrate_kbps": 400001})", "video_max_bitrate_kbps"},
        {R"({"video_keyframe_interval": 0})",
         "video_keyframe_interval must be an integer in 1..3600"},
        {R"({"video_keyframe_interval": 2.5})", "video_keyframe_interval"},
        {R"({"video_crf": 52})", "video_crf"},
        {R"({"video_preset": "placebo"})", "video_preset must be one of ultrafast, superfast"},
        {R"({"video_preset": 3})", "video_preset"},
        {R"({"video_encoder": "h265_magic"})", "video_encoder must be one of auto, libx264"},
        {R"({"video_bitrate_kbps": 9000, "video_max_bitrate_kbps": 3000})",
         "video_bitrate_kbps (9000) must not exceed video_max_bitrate_kbps (3000)"},
        {R"({"video_crf": 18, "video_keyframe_interval": -4})", "video_keyframe_interval"},
    };
    for (const auto& [text, message] : cases) {
        ServerOptions options;
        auto status = applyVideoConfig(nlohmann::json::parse(text), options);
        ASSERT_FALSE(status) << text;
        EXPECT_NE(status.message().find(message), std::string::npos)
            << text << ": " << status.message();
        EXPECT_EQ(options.render.video.crf, 23) << text << ": nothing applied";
        EXPECT_EQ(options.render.video.keyframeInterval, 300) << text;
    }
}

TEST(ServerMetrics, ReportsResidentBytesByKind) {
    ServerMetrics metrics;
    StructureCacheStats stats;
    stats.budgetBytes = 2048;
    stats.residentBytesByKind = {{"gradient", 800}, {"lightvol", 300}};
    stats.evictions = 7;
    metrics.structureCache.publish(stats);
    const std::string text = metrics.prometheusText();
    EXPECT_NE(text.find("obscura_gpu_resident_bytes{kind=\"gradient\"} 800\n"), std::string::npos);
    EXPECT_NE(text.find("obscura_gpu_resident_bytes{kind=\"lightvol\"} 300\n"), std::string::npos);
    EXPECT_NE(text.find("obscura_gpu_memory_budget_bytes 2048\n"), std::string::npos);
    EXPECT_NE(text.find("obscura_structure_cache_evictions_total 7\n"), std::string::npos);
}

}  // namespace
}  // namespace obscura
