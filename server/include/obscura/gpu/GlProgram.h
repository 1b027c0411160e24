#pragma once
// A linked GL program built from embedded shaders, with cached uniform locations.
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/gpu/ShaderSource.h"
#include "obscura/util/Result.h"

namespace obscura {

struct ShaderStage {
    GLenum stage;           // GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER
    std::string_view file;  // path inside shaders/
};

class GlProgram {
  public:
    // Compiles and links; errors carry the file:line annotated compiler log.
    static Result<GlProgram> build(std::initializer_list<ShaderStage> stages,
                                   std::span<const ShaderDefine> defines = {});

    GlProgram() = default;
    GLuint id() const { return mProgram.id(); }
    void use() const { glUseProgram(mProgram.id()); }

    // -1 when the uniform does not exist (or was optimised away).
    GLint uniform(std::string_view name) const;
    void set(std::string_view name, int value) const;
    void set(std::string_view name, float value) const;
    void set(std::string_view name, const glm::vec2& value) const;
    void set(std::string_view name, const glm::vec3& value) const;
    void set(std::string_view name, const glm::vec4& value) const;
    void set(std::string_view name, const glm::ivec2& value) const;
    void set(std::string_view name, const glm::ivec3& value) const;
    void set(std::string_view name, const glm::mat4& value) const;

  private:
    GlProgramName mProgram;
    mutable std::unordered_map<std::string, GLint> mLocations;
};

}  // namespace obscura
