// list_presets and presets: each preset's transfer_function is checked as
// set_tf is (ranges, order, max_tf_points), so a client can send it back
// unchanged; dataset_opened names the preset the server applied.
#include <string>

#include <gtest/gtest.h>

#include "DecoderTestSupport.h"

namespace obscura::protocol {
namespace {

using test::clientOk;
using E = ErrorCode;

std::string presets(const std::string& tf, const std::string& extra = "") {
    return R"({"type":"presets","seq":4,"presets":[{"name":"ct-bone")" + extra +
           R"(,"transfer_function":)" + tf + "}]}";
}

Presets serverOk(const std::string& text) {
    auto result = decodeServerMessage(text, {});
    EXPECT_TRUE(result) << text << ": " << (result ? "" : result.error().message);
    if (!result) return {};
    return std::get<Presets>(result->message);
}

TEST(PresetMessageDecoder, ListPresetsHasOnlySeq) {
    const auto m = std::get<ListPresets>(clientOk(R"({"type":"list_presets","seq":7})"));
    EXPECT_EQ(m.seq, 7u);
}

TEST(PresetMessageDecoder, PresetsCarrySetTfBodies) {
    const auto m = serverOk(presets(
        R"({"domain":"data","points":[{"value":-1000,"rgba":[0,0,0,0]},{"value":400,"rgba":[1,0.9,0.8,0.7]}]})",
        R"(,"description":"bone","modality":"CT")"));
    ASSERT_EQ(m.presets.size(), 1u);
    const TfPreset& p = m.presets[0];
    EXPECT_EQ(p.name, "ct-bone");
    EXPECT_EQ(p.description, "bone");
    EXPECT_EQ(p.modality, "CT");
    EXPECT_EQ(p.domain, TfDomain::Data);
    ASSERT_EQ(p.points.size(), 2u);
    EXPECT_EQ(p.points[0].value, -1000.0);
    EXPECT_EQ(p.points[1].rgba[3], 0.7);
    // Optional members absent: empty; the domain defaults to normalized.
    const auto bare = serverOk(presets(R"({"points":[{"value":0.5,"rgba":[1,1,1,1]}]})"));
    EXPECT_TRUE(bare.presets.at(0).description.empty());
    EXPECT_EQ(bare.presets.at(0).domain, TfDomain::Normalized);
}

TEST(PresetMessageDecoder, RefusesWhatSetTfWouldRefuse) {
    EXPECT_SERVER_REFUSED(presets(R"({"points":[{"value":1.5,"rgba":[1,1,1,1]}]})"), E::OutOfRange,
                          "presets[0].transfer_function.points[0].value");
    EXPECT_SERVER_REFUSED(presets(R"({"points":[{"value":0.5,"rgba":[1,1,2,1]}]})"), E::OutOfRange,
                          "presets[0].transfer_function.points[0].rgba[2]");
    EXPECT_SERVER_REFUSED(
        presets(R"({"points":[{"value":0.5,"rgba":[1,1,1,1]},{"value":0.4,"rgba":[1,1,1,1]}]})"),
        E::BadValue, "presets[0].transfer_function.points[1].value");
    EXPECT_SERVER_REFUSED(presets(R"({"points":[]})"), E::BadValue,
                          "presets[0].transfer_function.points");
    EXPECT_SERVER_REFUSED(R"({"type":"presets","seq":4,"presets":[{"name":"x"}]})", E::MissingField,
                          "presets[0].transfer_function");
    EXPECT_SERVER_REFUSED(
        R"({"type":"presets","seq":4,"presets":[{"name":"","transfer_function":{"points":[{"value":0,"rgba":[0,0,0,0]}]}}]})",
        E::BadValue, "presets[0].name");
    std::string points;
    for (std::uint32_t i = 0; i <= Limits{}.maxTfPoints; ++i)
        points += std::string(i ? "," : "") + R"({"value":0,"rgba":[0,0,0,0]})";
    EXPECT_SERVER_REFUSED(presets(R"({"points":[)" + points + "]}"), E::TooLarge,
                          "presets[0].transfer_function.points");
    std::string many = R"({"type":"presets","seq":4,"presets":[)";
    for (std::size_t i = 0; i <= MAX_PRESETS; ++i)
        many += std::string(i ? "," : "") +
                R"({"name":"p","transfer_function":{"points":[{"value":0,"rgba":[0,0,0,0]}]}})";
    EXPECT_SERVER_REFUSED(many + "]}", E::TooLarge, "presets");
}

TEST(PresetMessageDecoder, DatasetOpenedNamesTheAppliedPreset) {
    const std::string dataset = R"("dataset":{"id":"demo:ct","dims":[8,8,8],"type":"int16"})";
    auto named = decodeServerMessage(
        R"({"type":"dataset_opened","seq":2,"preset":"ct-bone",)" + dataset + "}", {});
    ASSERT_TRUE(named);
    EXPECT_EQ(std::get<DatasetOpened>(named->message).preset, "ct-bone");
    auto unnamed = decodeServerMessage(R"({"type":"dataset_opened","seq":2,)" + dataset + "}", {});
    ASSERT_TRUE(unnamed);
    EXPECT_TRUE(std::get<DatasetOpened>(unnamed->message).preset.empty());
}

}  // namespace
}  // namespace obscura::protocol
