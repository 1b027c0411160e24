#include "obscura/gpu/GlProgram.h"

#include <vector>

#include <glm/gtc/type_ptr.hpp>

namespace obscura {
namespace {

const char* stageName(GLenum stage) {
    switch (stage) {
        case GL_VERTEX_SHADER:
            return "vertex";
        case GL_FRAGMENT_SHADER:
            return "fragment";
        case GL_COMPUTE_SHADER:
            return "compute";
        default:
            return "shader";
    }
}

std::string infoLog(GLuint object, bool isProgram) {
    GLint length = 0;
    if (isProgram)
        glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
    else
        glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
    if (isProgram)
        glGetProgramInfoLog(object, length, nullptr, log.data());
    else
        glGetShaderInfoLog(object, length, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

}  // namespace

Result<GlProgram> GlProgram::build(std::initializer_list<ShaderStage> stages,
                                   std::span<const ShaderDefine> defines) {
    std::vector<GlShader> shaders;
    GlProgram program;
    program.mProgram = GlProgramName(glCreateProgram());
    for (const ShaderStage& stage : stages) {
        auto expanded = expandShader(embeddedShaders(), stage.file, defines);
        if (!expanded) return expanded.error();
        GlShader shader(glCreateShader(stage.stage));
        const char* source = expanded->source.c_str();
        glShaderSource(shader.id(), 1, &source, nullptr);
        glCompileShader(shader.id());
        GLint compiled = GL_FALSE;
        glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &compiled);
        if (compiled != GL_TRUE)
            return makeError("GlProgram::build(): " + std::string(stageName(stage.stage)) +
                             " shader " + std::string(stage.file) + " failed to compile:\n" +
                             expanded->annotateLog(infoLog(shader.id(), false)));
        glAttachShader(program.mProgram.id(), shader.id());
        shaders.push_back(std::move(shader));
    }
    glLinkProgram(program.mProgram.id());
    GLint linked = GL_FALSE;
    glGetProgramiv(program.mProgram.id(), GL_LINK_STATUS, &linked);
    if (linked != GL_TRUE) {
        std::string names;
        for (const ShaderStage& stage : stages) names += std::string(stage.file) + " ";
        return makeError("GlProgram::build(): linking " + names + "failed:\n" +
                         infoLog(program.mProgram.id(), true));
    }
    for (GlShader& shader : shaders) glDetachShader(program.mProgram.id(), shader.id());
    return program;
}

GLint GlProgram::uniform(std::string_view name) const {
    auto it = mLocations.find(std::string(name));
    if (it != mLocations.end()) return it->second;
    const std::string key(name);
    const GLint location = glGetUniformLocation(mProgram.id(), key.c_str());
    mLocations.emplace(key, location);
    return location;
}

void GlProgram::set(std::string_view name, int value) const {
    glProgramUniform1i(id(), uniform(name), value);
}
void GlProgram::set(std::string_view name, float value) const {
    glProgramUniform1f(id(), uniform(name), value);
}
void GlProgram::set(std::string_view name, const glm::vec2& value) const {
    glProgramUniform2fv(id(), uniform(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::vec3& value) const {
    glProgramUniform3fv(id(), uniform(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::vec4& value) const {
    glProgramUniform4fv(id(), uniform(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::ivec2& value) const {
    glProgramUniform2iv(id(), uniform(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::ivec3& value) const {
    glProgramUniform3iv(id(), uniform(name), 1, glm::value_ptr(value));
}
void GlProgram::set(std::string_view name, const glm::mat4& value) const {
    glProgramUniformMatrix4fv(id(), uniform(name), 1, GL_FALSE, glm::value_ptr(value));
}

}  // namespace obscura
