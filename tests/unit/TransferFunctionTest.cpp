#include "obscura/render/TransferFunction.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace obscura {
namespace {

TEST(TransferFunction, InterpolatesLinearlyAndClamps) {
    auto tf = TransferFunction::fromPoints(
        {{0.8, glm::vec4(1, 1, 1, 1)}, {0.2, glm::vec4(0, 0, 0, 0)}});  // unsorted on purpose
    ASSERT_TRUE(tf);
    EXPECT_FLOAT_EQ(tf->evaluate(0.5).a, 0.5f);
    EXPECT_FLOAT_EQ(tf->evaluate(0.0).a, 0.0f);
    EXPECT_FLOAT_EQ(tf->evaluate(1.0).r, 1.0f);
}

TEST(TransferFunction, OpacityCorrectionFollowsPowerLaw) {
    // a' = 1 - (1-a)^(dt/dt0): two half steps equal one full step.
    const double half = correctOpacity(0.3, 0.5);
    EXPECT_NEAR(1.0 - (1.0 - half) * (1.0 - half), 0.3, 1e-12);
    EXPECT_DOUBLE_EQ(correctOpacity(0.3, 1.0), 0.3);
    EXPECT_DOUBLE_EQ(correctOpacity(1.0, 0.25), 1.0);
    EXPECT_DOUBLE_EQ(correctOpacity(0.0, 4.0), 0.0);
}

TEST(TransferFunction, BakeAppliesCorrection) {
    auto tf = TransferFunction::fromPoints(
        {{0.0, glm::vec4(1, 0, 0, 0.5)}, {1.0, glm::vec4(1, 0, 0, 0.5)}});
    ASSERT_TRUE(tf);
    const auto table = tf->bake(16, 2.0);
    ASSERT_EQ(table.size(), 16u);
    EXPECT_NEAR(table[7].a, 0.75f, 1e-6f);
}

TEST(TransferFunction, ParsesBothPointForms) {
    auto tf = TransferFunction::fromJsonText(
        R"({"name":"t","points":[[0,0,0,0,0],{"value":1,"rgba":[1,0.5,0.25,1]}]})");
    ASSERT_TRUE(tf) << tf.message();
    EXPECT_EQ(tf->name(), "t");
    EXPECT_FLOAT_EQ(tf->evaluate(1.0).g, 0.5f);
}

TEST(TransferFunction, DataDomainMapsThroughValueRange) {
    auto tf = TransferFunction::fromJsonText(
        R"({"domain":"data","points":[{"value":-1000,"rgba":[0,0,0,0]},{"value":1000,"rgba":[1,1,1,1]}]})",
        ValueRange{-1000.0, 3000.0});
    ASSERT_TRUE(tf) << tf.message();
    EXPECT_DOUBLE_EQ(tf->points()[1].value, 0.5);
}

TEST(TransferFunction, RejectsBadInput) {
    EXPECT_FALSE(TransferFunction::fromJsonText("{not json"));
    EXPECT_FALSE(TransferFunction::fromJsonText(R"({"points":[]})"));
    EXPECT_FALSE(TransferFunction::fromJsonText(R"({"points":[[0,2,0,0,0]]})"));
    EXPECT_FALSE(TransferFunction::fromJsonText(R"({"points":[[0,0,0,0]]})"));
    EXPECT_FALSE(TransferFunction::fromJsonText(R"({"domain":"hu","points":[[0,0,0,0,0]]})"));
    auto missing = TransferFunction::load("/no/such/tf.json");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.message().find("ct-bone"), std::string::npos);  // lists presets
}

TEST(TransferFunction, EveryPresetLoads) {
    const auto names = TransferFunction::presetNames();
    EXPECT_GE(names.size(), 5u);
    for (const std::string& name : names) {
        auto tf = TransferFunction::load(name, ValueRange{0.0, 255.0});
        ASSERT_TRUE(tf) << name << ": " << tf.message();
        EXPECT_GE(tf->points().size(), 2u);
    }
}

TEST(TransferFunction, HashDistinguishesFunctions) {
    auto a = TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)}, {1.0, glm::vec4(1.0f)}});
    auto b = TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)}, {0.9, glm::vec4(1.0f)}});
    ASSERT_TRUE(a && b);
    EXPECT_NE(a->hash(), b->hash());
    EXPECT_EQ(a->hash(), a->hash());
}

}  // namespace
}  // namespace obscura
