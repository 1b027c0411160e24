#include "render/GradientVolume.h"

#include "obscura/gpu/GlAllocation.h"
#include "obscura/gpu/GlProgram.h"
#include "render/ShaderBindings.h"

namespace obscura {

Result<std::shared_ptr<GradientVolume>> GradientVolume::build(const VolumeTexture& volume) {
    const bool wide = volume.internalFormat() != GL_R8;
    std::vector<ShaderDefine> defines;
    if (wide) defines.push_back({"GRADIENT_RGBA16", "1"});
    auto program = GlProgram::build({{GL_COMPUTE_SHADER, "gradient_build.comp"}}, defines);
    if (!program) return program.error();

    const glm::ivec3 d = volume.dims();
    const GLenum format = wide ? GL_RGBA16 : GL_RGBA8;
    auto texture = allocateTexture3D(format, d, 1, "GradientVolume::build()");
    if (!texture) return texture.error();
    auto result = std::make_shared<GradientVolume>();
    result->mTexture = std::move(*texture);
    const GLuint id = result->mTexture.id();
    setTrilinearClampToEdge(result->mTexture);
    result->mBytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                     static_cast<std::size_t>(d.z) * (wide ? 8 : 4);

    program->use();
    program->set("uDims", d);
    program->set("uValueScale", volume.valueScale());
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    glBindImageTexture(IMAGE_GRADIENT_OUT, id, 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glDispatchCompute(static_cast<GLuint>((d.x + 7) / 8), static_cast<GLuint>((d.y + 7) / 8),
                      static_cast<GLuint>((d.z + 3) / 4));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    glBindImageTexture(IMAGE_GRADIENT_OUT, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glUseProgram(0);
    return result;
}

}  // namespace obscura
