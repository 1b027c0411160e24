#include "render/PassAccumulation.h"

#include "obscura/gpu/GlAllocation.h"
#include "render/CoreStructures.h"
#include "render/ShaderBindings.h"

namespace obscura {

Result<std::shared_ptr<PassAccumulation>> PassAccumulation::create(int width, int height) {
    auto color = allocateTexture2D(GL_RGBA32F, width, height, "PassAccumulation::create()");
    if (!color) return color.error();
    glTextureParameteri(color->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(color->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    GlFramebuffer framebuffer = createFramebuffer();
    glNamedFramebufferTexture(framebuffer.id(), GL_COLOR_ATTACHMENT0, color->id(), 0);
    if (glCheckNamedFramebufferStatus(framebuffer.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return makeError("PassAccumulation::create(): framebuffer incomplete");
    auto result = std::make_shared<PassAccumulation>();
    result->mColor = std::move(*color);
    result->mFramebuffer = std::move(framebuffer);
    result->mWidth = width;
    result->mHeight = height;
    result->mBytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 16;
    return result;
}

void PassAccumulation::clear() const {
    const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    glClearNamedFramebufferfv(mFramebuffer.id(), GL_COLOR, 0, zero);
}

void PassAccumulation::bindOutput(int passes) const {
    glBindFramebuffer(GL_FRAMEBUFFER, mFramebuffer.id());
    glViewport(0, 0, mWidth, mHeight);
    // dst += src / passes on every channel: the float target holds the mean.
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendColor(0.0f, 0.0f, 0.0f, 1.0f / static_cast<float>(passes));
    glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE);
}

Status PassAccumulation::resolve(RenderContext& context, FrameTarget& target) const {
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "pass_resolve.frag"}});
    if (!program) return program.error();
    glDisable(GL_BLEND);
    target.bind();
    (*program)->use();
    glBindTextureUnit(BINDING_PASS_ACCUMULATION, mColor.id());
    context.drawFullscreenTriangle();
    glBindTextureUnit(BINDING_PASS_ACCUMULATION, 0);
    glUseProgram(0);
    return {};
}

Status PassAccumulation::accumulate(
    RenderContext& context, FrameTarget& target, int passes,
    const std::function<void(int, const std::function<void()>&)>& drawPass) const {
    // The resolve program first: a failed compile draws nothing.
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "pass_resolve.frag"}});
    if (!program) return program.error();
    clear();
    for (int k = 0; k < passes; ++k) drawPass(k, [&] { bindOutput(passes); });
    return resolve(context, target);
}

Status drawPasses(RenderContext& context, FrameTarget& target, int passes,
                  const std::function<void(int, const std::function<void()>&)>& drawPass) {
    if (passes <= 1) {
        drawPass(0, [&] {
            target.bind();
            glDisable(GL_BLEND);
        });
        return {};
    }
    auto scratch = context.viewportScratch<PassAccumulation>(
        "pass-accumulation", core_structures::passAccumulation(), target.width(), target.height());
    if (!scratch) return scratch.error();
    return (*scratch)->accumulate(context, target, passes, drawPass);
}

}  // namespace obscura
