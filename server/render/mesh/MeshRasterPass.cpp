#include "render/mesh/MeshRasterPass.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "obscura/render/StructureKey.h"
#include "render/CoreStructures.h"
#include "render/ShaderBindings.h"
#include "render/ao/TriangleMesh.h"

namespace obscura {
namespace {

// Non-indexed triangles with flat normals (STL has no shared vertices
// worth keeping), position + normal per vertex, and the mesh's bounds.
class MeshVertices : public GpuStructure {
  public:
    static std::shared_ptr<MeshVertices> create(const TriangleMesh& mesh) {
        auto result = std::make_shared<MeshVertices>();
        std::vector<glm::vec3> data;
        data.reserve(mesh.corners.size() * 2);
        result->mLo = glm::vec3(std::numeric_limits<float>::max());
        result->mHi = -result->mLo;
        for (std::size_t t = 0; t + 2 < mesh.corners.size(); t += 3) {
            const glm::vec3& a = mesh.corners[t];
            const glm::vec3& b = mesh.corners[t + 1];
            const glm::vec3& c = mesh.corners[t + 2];
            glm::vec3 n = glm::cross(b - a, c - a);
            const float length = glm::length(n);
            n = length > 0.0f ? n / length : glm::vec3(0.0f, 0.0f, 1.0f);
            for (const glm::vec3* v : {&a, &b, &c}) {
                data.push_back(*v);
                data.push_back(n);
                result->mLo = glm::min(result->mLo, *v);
                result->mHi = glm::max(result->mHi, *v);
            }
        }
        result->mVertexCount = static_cast<GLsizei>(data.size() / 2);
        result->mBytes = data.size() * sizeof(glm::vec3);
        result->mBuffer = createBuffer();
        glNamedBufferStorage(result->mBuffer.id(), static_cast<GLsizeiptr>(result->mBytes),
                             data.data(), 0);
        result->mArray = createVertexArray();
        const GLuint vao = result->mArray.id();
        glVertexArrayVertexBuffer(vao, 0, result->mBuffer.id(), 0, 2 * sizeof(glm::vec3));
        for (GLuint attribute = 0; attribute < 2; ++attribute) {
            glEnableVertexArrayAttrib(vao, attribute);
            glVertexArrayAttribFormat(vao, attribute, 3, GL_FLOAT, GL_FALSE,
                                      attribute * static_cast<GLuint>(sizeof(glm::vec3)));
            glVertexArrayAttribBinding(vao, attribute, 0);
        }
        return result;
    }

    const GlVertexArray& array() const { return mArray; }
    GLsizei vertexCount() const { return mVertexCount; }
    glm::vec3 lo() const { return mLo; }
    glm::vec3 hi() const { return mHi; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlBuffer mBuffer;
    GlVertexArray mArray;
    GLsizei mVertexCount = 0;
    glm::vec3 mLo{0.0f};
    glm::vec3 mHi{0.0f};
    std::size_t mBytes = 0;
};

}  // namespace

std::shared_ptr<MeshSurfaceBuffers> MeshSurfaceBuffers::create(int width, int height) {
    auto b = std::make_shared<MeshSurfaceBuffers>();
    b->mWidth = width;
    b->mHeight = height;
    auto texture = [&](GLenum format) {
        GlTexture t = createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(t.id(), 1, format, width, height);
        glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        return t;
    };
    b->mSurface = texture(GL_RGBA32F);
    b->mColour = texture(GL_RGBA8);
    b->mDepth = texture(GL_DEPTH_COMPONENT32F);
    b->mFramebuffer = createFramebuffer();
    const GLuint fbo = b->mFramebuffer.id();
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, b->mSurface.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT1, b->mColour.id(), 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, b->mDepth.id(), 0);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(fbo, 2, buffers);
    b->mBytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 24;
    return b;
}

Result<std::shared_ptr<MeshSurfaceBuffers>> drawMeshSurfaces(RenderContext& context, int width,
                                                             int height) {
    const Scene& scene = context.scene();
    if (scene.meshes.empty()) return std::shared_ptr<MeshSurfaceBuffers>();
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "mesh_surface.vert"}, {GL_FRAGMENT_SHADER, "mesh_surface.frag"}});
    if (!program) return program.error();

    auto buffers = context.viewportScratch<MeshSurfaceBuffers>(
        "mesh-surfaces", core_structures::meshSurfaceBuffers(), width, height);
    if (!buffers) return buffers.error();

    std::vector<std::shared_ptr<MeshVertices>> vertices;
    for (const MeshInstance& instance : scene.meshes) {
        const std::string meshKey = StructureKey(scene, "mesh", core_structures::meshVertices())
                                        .withHex("mesh", instance.meshId)
                                        .str();
        auto built = context.cache().getOrBuild<MeshVertices>(
            meshKey, [&]() -> Result<std::shared_ptr<MeshVertices>> {
                return MeshVertices::create(*instance.mesh);
            });
        if (!built) return built.error();
        context.noteUse(meshKey, (*built)->memoryBytes());
        vertices.push_back(*built);
    }

    // The camera in the volume's local frame, as setRayUniforms() puts it.
    const Camera& camera = scene.camera;
    const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
    const glm::vec3 eye = toLocal * camera.eye;
    const glm::vec3 forward = toLocal * camera.forward();
    const glm::vec3 right = toLocal * camera.right();
    const glm::vec3 up = toLocal * camera.trueUp();
    const bool ortho = camera.projection == Projection::Orthographic;

    // Near and far planes around the meshes' transformed bounds.
    float nearest = std::numeric_limits<float>::max();
    float farthest = 0.0f;
    for (std::size_t i = 0; i < scene.meshes.size(); ++i)
        for (int corner = 0; corner < 8; ++corner) {
            const glm::vec3 lo = vertices[i]->lo();
            const glm::vec3 hi = vertices[i]->hi();
            const glm::vec3 c((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                              (corner & 4) ? hi.z : lo.z);
            const glm::vec3 p = glm::vec3(scene.meshes[i].transform * glm::vec4(c, 1.0f));
            const float depth = glm::dot(p - eye, forward);
            nearest = std::min(nearest, depth);
            farthest = std::max(farthest, depth);
        }
    farthest = farthest * 1.01f + 1e-3f;
    nearest = ortho ? std::max(nearest * 0.99f, 0.0f)
                    : std::clamp(nearest * 0.99f, farthest * 1e-5f, farthest);

    glm::mat4 view(1.0f);
    for (int c = 0; c < 3; ++c) {
        view[c][0] = right[c];
        view[c][1] = up[c];
        view[c][2] = -forward[c];
    }
    view[3] = glm::vec4(-glm::dot(right, eye), -glm::dot(up, eye), glm::dot(forward, eye), 1.0f);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float half = camera.orthoHeight * 0.5f;
    const glm::mat4 projection =
        ortho ? glm::ortho(-half * aspect, half * aspect, -half, half, nearest, farthest)
              : glm::perspective(glm::radians(camera.fovYDegrees), aspect, nearest, farthest);

    glBindFramebuffer(GL_FRAMEBUFFER, (*buffers)->framebuffer().id());
    glViewport(0, 0, width, height);
    const float noSurface[4] = {0.0f, 0.0f, 0.0f, -1.0f};
    const float noColour[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const float farDepth = 1.0f;
    glClearNamedFramebufferfv((*buffers)->framebuffer().id(), GL_COLOR, 0, noSurface);
    glClearNamedFramebufferfv((*buffers)->framebuffer().id(), GL_COLOR, 1, noColour);
    glClearNamedFramebufferfv((*buffers)->framebuffer().id(), GL_DEPTH, 0, &farDepth);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    const GlProgram& p = **program;
    p.use();
    p.set("uViewProjection", projection * view);
    p.set("uEye", eye);
    p.set("uForward", forward);
    p.set("uOrthographic", ortho ? 1 : 0);
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
        const MeshInstance& instance = scene.meshes[i];
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(instance.transform)));
        p.set("uModel", instance.transform);
        p.set("uNormalMatrix", glm::mat4(normalMatrix));
        p.set("uColour", glm::vec4(instance.colour, instance.opacity));
        glBindVertexArray(vertices[i]->array().id());
        glDrawArrays(GL_TRIANGLES, 0, vertices[i]->vertexCount());
    }
    glBindVertexArray(0);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    return *buffers;
}

void bindMeshSurfaces(const GlProgram& program, const Scene& scene,
                      const MeshSurfaceBuffers& buffers) {
    glBindTextureUnit(BINDING_MESH_SURFACE, buffers.surface().id());
    glBindTextureUnit(BINDING_MESH_COLOUR, buffers.colour().id());
    // The scene light as the ray cast's Phong shading takes it.
    program.set("uMeshLightDir", scene.toLightLocal());
    program.set("uMeshLightColour", scene.light.color * scene.light.intensity);
}

}  // namespace obscura
