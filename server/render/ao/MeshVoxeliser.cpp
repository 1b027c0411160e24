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
    std::vector<glm::vec4> corners;
    corners.reserve(mesh.corners.size());
    for (const glm::vec3& c : mesh.corners) {
        const glm::vec4 v = toVoxel * glm::vec4(c, 1.0f);
        corners.emplace_back(glm::vec3(v) / v.w, 0.0f);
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
    glDispatchCompute((static_cast<GLuint>(triangles) + 63) / 64, 1, 1);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                    GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_MESH_TRIANGLES, 0);
    glUseProgram(0);
    return volume;
}

}  // namespace obscura
