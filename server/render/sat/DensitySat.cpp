#include "render/sat/DensitySat.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "obscura/gpu/GlProgram.h"
#include "render/ShaderBindings.h"

namespace obscura {
namespace {

constexpr GLuint COLUMN_GROUP = 64;  // local_size_x of sat_scan_columns.comp

}  // namespace

Result<std::shared_ptr<DensitySat>> DensitySat::build(const VolumeTexture& volume,
                                                      ScanSchedule schedule) {
    const ShaderDefine define3d[] = {{"SAT_3D", "1"}};
    const bool sequential = resolveSchedule(schedule) == ScanSchedule::Sequential;
    std::vector<ShaderDefine> rowDefines = {{"SAT_3D", "1"}};
    if (sequential) rowDefines.push_back({"SAT_SEQUENTIAL_ROWS", "1"});
    auto rows = GlProgram::build({{GL_COMPUTE_SHADER, "sat_scan_rows.comp"}}, rowDefines);
    if (!rows) return rows.error();
    auto columns = GlProgram::build({{GL_COMPUTE_SHADER, "sat_scan_columns.comp"}}, define3d);
    if (!columns) return columns.error();

    glFinish();
    const auto start = std::chrono::steady_clock::now();
    const glm::ivec3 d = volume.dims();
    auto result = std::make_shared<DensitySat>();
    result->mDims = d;
    result->mQuantMax = volume.internalFormat() == GL_R8 ? 255.0f : 65535.0f;
    result->mTexture = createTexture(GL_TEXTURE_3D);
    const GLuint id = result->mTexture.id();
    glTextureStorage3D(id, 1, GL_R32UI, d.x, d.y, d.z);
    // Integer textures are complete only with nearest filtering; lookups
    // use texelFetch anyway.
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    result->mBytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                     static_cast<std::size_t>(d.z) * 4;

    glBindImageTexture(IMAGE_SAT, id, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
    // x: one workgroup per (y, z) line, reading the scalar texture.
    rows->use();
    rows->set("uLength", d.x);
    rows->set("uQuantMax", result->mQuantMax);
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    if (sequential) {
        rows->set("uRows", d.y);
        glDispatchCompute((static_cast<GLuint>(d.y) + COLUMN_GROUP - 1) / COLUMN_GROUP,
                          static_cast<GLuint>(d.z), 1);
    } else {
        glDispatchCompute(static_cast<GLuint>(d.y), static_cast<GLuint>(d.z), 1);
    }
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    // y then z, in place, one thread per column.
    columns->use();
    columns->set("uDims", d);
    const GLuint groupsX = (static_cast<GLuint>(d.x) + COLUMN_GROUP - 1) / COLUMN_GROUP;
    columns->set("uAxis", 1);
    glDispatchCompute(groupsX, static_cast<GLuint>(d.z), 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    columns->set("uAxis", 2);
    glDispatchCompute(groupsX, static_cast<GLuint>(d.y), 1);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_SAT, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
    glUseProgram(0);
    glFinish();
    result->mBuildMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace obscura
