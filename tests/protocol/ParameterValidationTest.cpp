#include <cmath>

#include <gtest/gtest.h>

#include "ProtocolSamples.h"
#include "obscura/protocol/ParameterValidation.h"

namespace obscura::protocol {
namespace {

using nlohmann::json;

json phongSchema() {
    return test::sampleMethods()[0]["parameters"];
}

void expectRefused(const json& parameters, ErrorCode code, const std::string& field) {
    auto r = validateMethodParameters(phongSchema(), parameters);
    ASSERT_FALSE(r) << parameters.dump();
    EXPECT_EQ(toString(r.error().code), toString(code))
        << parameters.dump() << " " << r.error().message;
    EXPECT_EQ(r.error().field, field) << parameters.dump();
}

TEST(ParameterValidation, CompletesWithDefaults) {
    auto r = validateMethodParameters(phongSchema(), json{{"shininess", 8}});
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(
        *r,
        json::parse(R"({"shininess":8,"steps":512,"shadows":false,"tint":[1,1,1],"mode":"dvr"})"));
}

TEST(ParameterValidation, AcceptsEveryType) {
    auto r = validateMethodParameters(
        phongSchema(),
        json::parse(
            R"({"shininess":1.5,"steps":4096,"shadows":true,"tint":[0,0.5,1],"mode":"mip"})"));
    ASSERT_TRUE(r) << r.error().message;
}

TEST(ParameterValidation, RejectsUnknownParameter) {
    expectRefused(json{{"radius", 1}}, ErrorCode::BadValue, "parameters.radius");
}

TEST(ParameterValidation, RejectsOutOfRangeNumbers) {
    expectRefused(json{{"shininess", 0.5}}, ErrorCode::OutOfRange, "parameters.shininess");
    expectRefused(json{{"shininess", 129}}, ErrorCode::OutOfRange, "parameters.shininess");
    expectRefused(json{{"steps", 0}}, ErrorCode::OutOfRange, "parameters.steps");
}

TEST(ParameterValidation, RejectsNaNAndInfinity) {
    expectRefused(json{{"shininess", std::nan("")}}, ErrorCode::BadValue, "parameters.shininess");
    expectRefused(json{{"shininess", INFINITY}}, ErrorCode::BadValue, "parameters.shininess");
}

TEST(ParameterValidation, RejectsWrongTypes) {
    expectRefused(json{{"shininess", "8"}}, ErrorCode::BadValue, "parameters.shininess");
    expectRefused(json{{"steps", 2.5}}, ErrorCode::BadValue, "parameters.steps");
    expectRefused(json{{"shadows", "yes"}}, ErrorCode::BadValue, "parameters.shadows");
    expectRefused(json{{"shadows", 2}}, ErrorCode::BadValue, "parameters.shadows");
    expectRefused(json{{"tint", 1}}, ErrorCode::BadValue, "parameters.tint");
    expectRefused(json{{"tint", {1, 1}}}, ErrorCode::BadValue, "parameters.tint");
    expectRefused(json{{"tint", {1, "x", 1}}}, ErrorCode::BadValue, "parameters.tint[1]");
    expectRefused(json{{"tint", {1, 1, 2}}}, ErrorCode::OutOfRange, "parameters.tint[2]");
    expectRefused(json{{"mode", "iso"}}, ErrorCode::BadValue, "parameters.mode");
    expectRefused(json{{"mode", 0}}, ErrorCode::BadValue, "parameters.mode");
    expectRefused(json::array(), ErrorCode::BadValue, "parameters");
}

TEST(ParameterValidation, NormalisesNumericBools) {
    auto r = validateMethodParameters(phongSchema(), json{{"shadows", 1}});
    ASSERT_TRUE(r);
    EXPECT_EQ((*r)["shadows"], true);
}

TEST(ParameterValidation, RejectsBrokenSchema) {
    auto r = validateMethodParameters(json::object(), json::object());
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::Internal);
    auto r2 = validateMethodParameters(json::parse(R"([{"name":"a"}])"), json::object());
    ASSERT_FALSE(r2);
    EXPECT_EQ(r2.error().field, "schema[0]");
}

TEST(ParameterValidation, PassesThroughTypesNewerThanTheLibrary) {
    auto r =
        validateMethodParameters(json::parse(R"([{"name":"v","type":"vec4","default":[0,0,0,0]}])"),
                                 json{{"v", {1, 2, 3, 4}}});
    ASSERT_TRUE(r);
    EXPECT_EQ((*r)["v"], json({1, 2, 3, 4}));
}

TEST(ParameterValidation, ValidatesSetMethodAgainstCapabilities) {
    const json methods = test::sampleMethods();
    auto ok = validateSetMethod(methods, SetMethod{1, "ea", json::object()});
    ASSERT_TRUE(ok);
    EXPECT_EQ(*ok, json::object());
    auto unknown = validateSetMethod(methods, SetMethod{1, "vct", json::object()});
    ASSERT_FALSE(unknown);
    EXPECT_EQ(unknown.error().code, ErrorCode::NotFound);
    EXPECT_EQ(unknown.error().field, "name");
    auto bad = validateSetMethod(methods, SetMethod{1, "phong", json{{"steps", -1}}});
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().field, "parameters.steps");
}

}  // namespace
}  // namespace obscura::protocol
