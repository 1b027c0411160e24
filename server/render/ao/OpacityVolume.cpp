#include "render/ao/OpacityVolume.h"

#include <algorithm>
#include <chrono>

#include "render/ShaderBindings.h"
#include "render/ao/MeshVoxeliser.h"

namespace obscura {
namespace {

constexpr GLuint GROUP = 4;  // local_size of opacity_volume.comp

GLuint groups(int n) {
    return (static_cast<GLuint>(n) + GROUP - 1) / GROUP;
}

// Mesh coordinates -> voxel index space of a volume of `dims` voxels in a
// box of `boxSize` mm centred at the origin.
glm::mat4 meshToVoxel(const glm::mat4& transform, glm::ivec3 dims, glm::vec3 boxSize) {
    const glm::vec3 d(dims);
    glm::mat4 toVoxel(1.0f);
    for (int i = 0; i < 3; ++i) toVoxel[i][i] = d[i] / boxSize[i];
    toVoxel[3] = glm::vec4(0.5f * d, 1.0f);
    return toVoxel * transform;
}

Status mergeMeshes(ProgramCache& programs, GLuint opacity, glm::ivec3 source, glm::ivec3 dims,
                   int factor, const std::vector<MeshInstance>& meshes, glm::vec3 boxSize) {
    auto merge = programs.get({{GL_COMPUTE_SHADER, "mesh_merge.comp"}});
    if (!merge) return merge.error();
    for (const MeshInstance& instance : meshes) {
        if (!instance.mesh || instance.opacity <= 0.0f) continue;
        auto occupancy = voxeliseMesh(programs, *instance.mesh,
                                      meshToVoxel(instance.transform, source, boxSize), source);
        if (!occupancy) return occupancy.error();
        const GlProgram& p = **merge;
        p.use();
        p.set("uSourceDims", source);
        p.set("uDims", dims);
        p.set("uFactor", factor);
        p.set("uMeshOpacity", instance.opacity);
        glBindTextureUnit(BINDING_MESH_OCCUPANCY, occupancy->id());
        glBindImageTexture(IMAGE_VAO_OUT, opacity, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R16F);
        glDispatchCompute(groups(dims.x), groups(dims.y), groups(dims.z));
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                        GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R16F);
        glBindTextureUnit(BINDING_MESH_OCCUPANCY, 0);
    }
    glUseProgram(0);
    return {};
}

}  // namespace

Result<std::shared_ptr<OpacityVolume>> OpacityVolume::build(
    ProgramCache& programs, const VolumeTexture& volume,
    const TransferFunctionTexture& opacityTable, int factor, bool mipmapped,
    const std::vector<MeshInstance>& meshes, glm::vec3 boxSize) {
    if (factor != 1 && factor != 2 && factor != 4)
        return makeError("opacity volume: factor must be 1, 2 or 4");
    auto program = programs.get({{GL_COMPUTE_SHADER, "opacity_volume.comp"}});
    if (!program) return program.error();

    glFinish();
    const auto start = std::chrono::steady_clock::now();
    auto result = std::make_shared<OpacityVolume>();
    const glm::ivec3 source = volume.dims();
    const glm::ivec3 d = (source + factor - 1) / factor;
    result->mDims = d;
    result->mFactor = factor;
    result->mTexScale = glm::vec3(source) / (glm::vec3(d) * static_cast<float>(factor));
    int levels = 1;
    if (mipmapped)
        for (int edge = std::max({d.x, d.y, d.z}); edge > 1; edge /= 2) ++levels;
    result->mLevels = levels;

    result->mTexture = createTexture(GL_TEXTURE_3D);
    const GLuint id = result->mTexture.id();
    glTextureStorage3D(id, levels, GL_R16F, d.x, d.y, d.z);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, mipmapped ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    // Outside the volume is empty space.
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(id, wrap, GL_CLAMP_TO_BORDER);
    glTextureParameterfv(id, GL_TEXTURE_BORDER_COLOR, zero);
    std::size_t bytes = 0;
    for (int level = 0; level < levels; ++level) {
        const glm::ivec3 l = glm::max(d >> level, glm::ivec3(1));
        bytes += static_cast<std::size_t>(l.x) * static_cast<std::size_t>(l.y) *
                 static_cast<std::size_t>(l.z) * 2;
    }
    result->mBytes = bytes;

    const GlProgram& p = **program;
    p.use();
    p.set("uSourceDims", source);
    p.set("uDims", d);
    p.set("uFactor", factor);
    p.set("uValueScale", volume.valueScale());
    p.set("uValueBias", volume.valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    glBindTextureUnit(BINDING_AO_TRANSFER_FUNCTION, opacityTable.texture().id());
    glBindImageTexture(IMAGE_VAO_OUT, id, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R16F);
    glDispatchCompute(groups(d.x), groups(d.y), groups(d.z));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                    GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R16F);
    glUseProgram(0);
    if (Status st = mergeMeshes(programs, id, source, d, factor, meshes, boxSize); !st)
        return st.error();
    // Box-filtered mips average opacity (not extinction): the cone tracer's
    // approximation, documented in docs/methods/vao.md.
    if (mipmapped) glGenerateTextureMipmap(id);
    glFinish();
    result->mBuildMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace obscura
