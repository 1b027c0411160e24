#include "render/GradientBuild.h"

#include <algorithm>

#include "obscura/gpu/GlAllocation.h"
#include "obscura/gpu/GlProgram.h"
#include "obscura/render/RenderContext.h"
#include "render/ShaderBindings.h"

namespace obscura {

namespace {

// gradient_build.comp's work group is 8 x 8 x 4: boxes are whole groups.
constexpr int GROUP_XY = 8;
constexpr int BOX_SLICES = 4;
// About 16 ms a box on llvmpipe (30 M voxels/s), well under a frame's
// structure budget's worth of work on a GPU.
constexpr std::int64_t BOX_VOXELS = std::int64_t{1} << 19;

}  // namespace

Result<std::shared_ptr<GradientBuild>> GradientBuild::begin(const VolumeTexture& volume) {
    auto build = std::make_shared<GradientBuild>();
    build->mDims = volume.dims();
    build->mWide = volume.internalFormat() != GL_R8;
    const glm::ivec3 d = build->mDims;
    auto texture =
        allocateTexture3D(build->mWide ? GL_RGBA16 : GL_RGBA8, d, 1, "GradientBuild::begin()");
    if (!texture) return texture.error();
    build->mTexture = std::move(*texture);
    setTrilinearClampToEdge(build->mTexture);
    build->mBytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                    static_cast<std::size_t>(d.z) * (build->mWide ? 8 : 4);
    // Rows per box: whole work groups, as many as keep it near BOX_VOXELS.
    const std::int64_t rows = BOX_VOXELS / (static_cast<std::int64_t>(d.x) * BOX_SLICES);
    const int groups = static_cast<int>(std::clamp<std::int64_t>(rows / GROUP_XY, 1, 1 << 20));
    build->mRowsPerBox = std::min(groups * GROUP_XY, (d.y + GROUP_XY - 1) / GROUP_XY * GROUP_XY);
    build->mBoxesPerSlab = (d.y + build->mRowsPerBox - 1) / build->mRowsPerBox;
    build->mBoxes = build->mBoxesPerSlab * ((d.z + BOX_SLICES - 1) / BOX_SLICES);
    return build;
}

Status GradientBuild::advance(ProgramCache& programs, const VolumeTexture& volume,
                              std::optional<Clock::time_point> deadline) {
    if (done()) return {};
    std::vector<ShaderDefine> defines;
    if (mWide) defines.push_back({"GRADIENT_RGBA16", "1"});
    auto program = programs.get({{GL_COMPUTE_SHADER, "gradient_build.comp"}}, defines);
    if (!program) return program.error();
    const GlProgram& p = **program;
    const GLenum format = mWide ? GL_RGBA16 : GL_RGBA8;
    p.use();
    p.set("uDims", mDims);
    p.set("uValueScale", volume.valueScale());
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    glBindImageTexture(IMAGE_GRADIENT_OUT, mTexture.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    const auto groupsX = static_cast<GLuint>((mDims.x + GROUP_XY - 1) / GROUP_XY);
    do {
        const glm::ivec3 origin(0, (mNextBox % mBoxesPerSlab) * mRowsPerBox,
                                (mNextBox / mBoxesPerSlab) * BOX_SLICES);
        const int rows = std::min(mRowsPerBox, mDims.y - origin.y);
        p.set("uOrigin", origin);
        glDispatchCompute(groupsX, static_cast<GLuint>((rows + GROUP_XY - 1) / GROUP_XY), 1);
        ++mNextBox;
        // Waited for, so that the deadline measures the work (without a
        // deadline nothing waits: the draw that reads it follows in order).
        if (deadline) glFinish();
    } while (!done() && (!deadline || Clock::now() < *deadline));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    glBindImageTexture(IMAGE_GRADIENT_OUT, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glUseProgram(0);
    return {};
}

std::shared_ptr<GradientVolume> GradientBuild::finish() {
    if (!done()) return nullptr;
    auto volume = GradientVolume::adopt(std::move(mTexture), mBytes);
    mBytes = 0;
    return volume;
}

}  // namespace obscura
