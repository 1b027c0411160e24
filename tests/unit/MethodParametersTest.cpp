#include "obscura/render/MethodParameters.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "obscura/render/RenderMethod.h"

namespace obscura {
namespace {

const std::vector<ParameterSpec> kSchema = {
    {"radius", ParameterType::Float, 0.0, 10.0, {2.0}, {}, "r"},
    {"rays", ParameterType::Int, 1, 64, {8}, {}, "n"},
    {"halo", ParameterType::Bool, 0, 1, {0}, {}, "b"},
    {"color", ParameterType::Color, 0, 1, {1, 1, 1}, {}, "c"},
    {"falloff", ParameterType::Enum, 0, 0, {0}, {"linear", "gaussian"}, "e"},
};

TEST(MethodParameters, DefaultsAndAssignments) {
    auto v = ParameterValues::defaults(kSchema);
    EXPECT_DOUBLE_EQ(v.number("radius"), 2.0);
    EXPECT_TRUE(v.setFromString(kSchema, "radius=3.5"));
    EXPECT_TRUE(v.setFromString(kSchema, "halo=true"));
    EXPECT_TRUE(v.setFromString(kSchema, "color=1,0.5,0"));
    EXPECT_TRUE(v.setFromString(kSchema, "falloff=gaussian"));
    EXPECT_DOUBLE_EQ(v.number("radius"), 3.5);
    EXPECT_TRUE(v.flag("halo"));
    EXPECT_DOUBLE_EQ(v.components("color")[1], 0.5);
    EXPECT_DOUBLE_EQ(v.number("falloff"), 1.0);
}

TEST(MethodParameters, RejectsWithTheFieldNamed) {
    auto v = ParameterValues::defaults(kSchema);
    auto unknown = v.setFromString(kSchema, "radiuss=1");
    ASSERT_FALSE(unknown);
    EXPECT_NE(unknown.message().find("radius"), std::string::npos);  // lists known names
    EXPECT_FALSE(v.setFromString(kSchema, "radius=11"));
    EXPECT_FALSE(v.setFromString(kSchema, "radius=nan"));
    EXPECT_FALSE(v.setFromString(kSchema, "rays=2.5"));
    EXPECT_FALSE(v.setFromString(kSchema, "color=1,1"));
    EXPECT_FALSE(v.setFromString(kSchema, "falloff=cubic"));
    EXPECT_FALSE(v.setFromString(kSchema, "noequals"));
    EXPECT_FALSE(v.setFromJson(kSchema, "radius", nlohmann::json("x")));
    EXPECT_DOUBLE_EQ(v.number("radius"), 2.0);  // failed sets change nothing
}

TEST(MethodParameters, SchemaJsonCarriesRangesAndDefaults) {
    const nlohmann::json j = schemaToJson(kSchema);
    ASSERT_EQ(j.size(), 5u);
    EXPECT_EQ(j[0]["type"], "float");
    EXPECT_EQ(j[0]["max"], 10.0);
    EXPECT_EQ(j[2]["default"], false);
    EXPECT_EQ(j[4]["default"], "linear");
}

TEST(MethodParameters, BuiltinMethodsDescribeThemselves) {
    const auto methods = createBuiltinMethods();
    ASSERT_GE(methods.size(), 2u);
    for (const auto& m : methods) {
        const nlohmann::json d = m->describe();
        EXPECT_EQ(d["name"], std::string(m->name()));
        EXPECT_FALSE(d["structures"].empty());
        // Every default is inside its own range.
        auto values = ParameterValues::defaults(m->parameters());
        for (const ParameterSpec& spec : m->parameters())
            EXPECT_TRUE(values.set(m->parameters(), spec.name, spec.defaultValue)) << spec.name;
    }
}

}  // namespace
}  // namespace obscura
