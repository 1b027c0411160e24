#include "render/ao/BilateralBlur.h"

#include <algorithm>

#include "render/ShaderBindings.h"

namespace obscura {

Status bilateralBlur(ProgramCache& programs, const GlTexture& input, const GlTexture& output,
                     int width, int height, int radius, float depthSigma, int firstRow,
                     int rowCount) {
    if (rowCount <= 0) {
        firstRow = 0;
        rowCount = height;
    }
    auto program = programs.get({{GL_COMPUTE_SHADER, "bilateral_blur.comp"}});
    if (!program) return program.error();
    const GlProgram& p = **program;
    p.use();
    glProgramUniform2i(p.id(), p.uniform("uSize"), width, height);
    glProgramUniform2i(p.id(), p.uniform("uRows"), firstRow, rowCount);
    p.set("uRadius", std::max(radius, 0));
    p.set("uDepthSigma", std::max(depthSigma, 1e-6f));
    // The input may have been written by a fragment shader's imageStore.
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindTextureUnit(BINDING_VAO_AO, input.id());
    glBindImageTexture(IMAGE_VAO_OUT, output.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glDispatchCompute((static_cast<GLuint>(width) + 7) / 8, (static_cast<GLuint>(rowCount) + 7) / 8,
                      1);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_TEXTURE_UPDATE_BARRIER_BIT);
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glUseProgram(0);
    return {};
}

}  // namespace obscura
