#include "render/ao/MeshVoxeliser.h"

#include <vector>

#include "render/ShaderBindings.h"

namespace obscura {

Result<GlTexture> voxeliseMesh(ProgramCache& programs, const TriangleMesh& mesh,
                               const glm::mat4& toVoxel, glm::ivec3 dims) {
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) return makeError("voxelise: empty grid");
    auto program = programs.get({{GL_COMPUTE_SHADER, "mesh_voxelise.comp"}});
    if (!program) return program.error();

    GlTexture volume = createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(volume.id(), 1, GL_R8UI, dims.x, dims.y, dims.z);
    glTextureParameteri(volume.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(volume.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const GLuint zero = 0;
    glClearTexImage(volume.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    const std::size_t triangles = mesh.triangleCount();
    if (triangles == 0) return volume;

    // Corners in voxel space, std430 vec4s.
    // ... and the largest y and z extent (in voxels) of a triangle's
    // bounding box inside the grid: one invocation per x row of it.
    std::vector<glm::vec4> corners;
    corners.reserve(mesh.corners.size());
    glm::ivec2 rows(1);
    for (std::size_t t = 0; t < triangles; ++t) {
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (std::size_t k = 0; k < 3; ++k) {
            const glm::vec4 v = toVoxel * glm::vec4(mesh.corners[3 * t + k], 1.0f);
            const glm::vec3 p = glm::vec3(v) / v.w;
            corners.emplace_back(p, 0.0f);
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        const glm::vec3 clampLo = glm::clamp(glm::floor(lo), glm::vec3(0.0f), glm::vec3(dims - 1));
        const glm::vec3 clampHi = glm::clamp(glm::floor(hi), glm::vec3(0.0f), glm::vec3(dims - 1));
        rows = glm::max(rows, glm::ivec2(clampHi.y - clampLo.y, clampHi.z - clampLo.z) + 1);
    }
    GlBuffer buffer = createBuffer();
    glNamedBufferStorage(buffer.id(), static_cast<GLsizeiptr>(corners.size() * sizeof(glm::vec4)),
                         corners.data(), 0);

    const GlProgram& p = **program;
    p.use();
    p.set("uDims", dims);
    p.set("uTriangles", static_cast<int>(triangles));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_MESH_TRIANGLES, buffer.id());
    glBindImageTexture(IMAGE_VAO_OUT, volume.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
    glDispatchCompute((static_cast<GLuint>(triangles) + 63) / 64, static_cast<GLuint>(rows.x),
                      static_cast<GLuint>(rows.y));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                    GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_MESH_TRIANGLES, 0);
    glUseProgram(0);
    return volume;
}

}  // namespace obscura
