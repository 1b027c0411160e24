#include <gtest/gtest.h>

#include "obscura/gpu/GlProgram.h"
#include "obscura/gpu/ShaderSource.h"
#include "obscura/util/EmbeddedFile.h"
#include "render/ShaderBindings.h"

namespace obscura {
namespace {

GLint samplerUnit(const GlProgram& program, const char* name) {
    GLint unit = -1;
    glGetUniformiv(program.id(), program.uniform(name), &unit);
    return unit;
}

TEST(ShaderGLTest, BindingsInGlslMatchCpp) {
    auto ea = GlProgram::build(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "raycast.frag"}});
    ASSERT_TRUE(ea) << ea.message();
    EXPECT_EQ(samplerUnit(*ea, "uVolume"), BINDING_VOLUME);
    EXPECT_EQ(samplerUnit(*ea, "uTransferFunction"), BINDING_TRANSFER_FUNCTION);
    EXPECT_EQ(samplerUnit(*ea, "uOccupancy"), BINDING_OCCUPANCY);
    const ShaderDefine phong[] = {{"SHADING_PHONG", "1"}};
    auto lit = GlProgram::build(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "raycast.frag"}}, phong);
    ASSERT_TRUE(lit) << lit.message();
    EXPECT_EQ(samplerUnit(*lit, "uVolume"), BINDING_GRADIENT);
}

TEST(ShaderGLTest, EveryComputeVariantCompiles) {
    auto narrow = GlProgram::build({{GL_COMPUTE_SHADER, "gradient_build.comp"}});
    EXPECT_TRUE(narrow) << narrow.message();
    const ShaderDefine wide[] = {{"GRADIENT_RGBA16", "1"}};
    auto wideProgram = GlProgram::build({{GL_COMPUTE_SHADER, "gradient_build.comp"}}, wide);
    EXPECT_TRUE(wideProgram) << wideProgram.message();
}

TEST(ShaderGLTest, CompileErrorNamesIncludedFileAndLine) {
    const EmbeddedFile files[] = {
        {"main.frag",
         "#version 450 core\n#include \"lib.glsl\"\nout vec4 c;\nvoid main() { c = f(); }\n"},
        {"lib.glsl", "// helper\nvec4 f() {\n  return undefinedThing;\n}\n"},
    };
    auto expanded = expandShader(files, "main.frag");
    ASSERT_TRUE(expanded) << expanded.message();
    GlShader shader(glCreateShader(GL_FRAGMENT_SHADER));
    const char* source = expanded->source.c_str();
    glShaderSource(shader.id(), 1, &source, nullptr);
    glCompileShader(shader.id());
    GLint ok = GL_TRUE;
    glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
    ASSERT_EQ(ok, GL_FALSE);
    char log[4096] = {};
    glGetShaderInfoLog(shader.id(), sizeof log, nullptr, log);
    const std::string annotated = expanded->annotateLog(log);
    EXPECT_NE(annotated.find("lib.glsl:3"), std::string::npos) << annotated;
}

TEST(ShaderGLTest, MissingIncludeIsAnError) {
    const EmbeddedFile files[] = {{"a.frag", "#version 450 core\n#include \"nope.glsl\"\n"}};
    auto expanded = expandShader(files, "a.frag");
    ASSERT_FALSE(expanded);
    EXPECT_NE(expanded.message().find("nope.glsl"), std::string::npos);
}

}  // namespace
}  // namespace obscura
