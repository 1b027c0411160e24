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
