#pragma once
// Rasterises the scene meshes into a surface buffer (docs/meshes.md) that
// the ray cast reads to stop at the nearest mesh and composite it: per
// pixel the viewer-facing normal in the volume's local frame and the ray
// distance t (mm, as raycast.frag's t; -1 where no mesh), and the mesh's
// colour and opacity. Vertex buffers are cached per mesh, the surface
// buffers per viewport.
#include <memory>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureCache.h"

namespace obscura {

class MeshSurfaceBuffers : public GpuStructure {
  public:
    static std::shared_ptr<MeshSurfaceBuffers> create(int width, int height);

    const GlTexture& surface() const { return mSurface; }  // RGBA32F: normal, t
    const GlTexture& colour() const { return mColour; }    // RGBA8: colour, opacity
    const GlFramebuffer& framebuffer() const { return mFramebuffer; }
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mSurface;
    GlTexture mColour;
    GlTexture mDepth;
    GlFramebuffer mFramebuffer;
    int mWidth = 0;
    int mHeight = 0;
    std::size_t mBytes = 0;
};

// Draws context.scene().meshes into buffers sized width x height (cached
// under viewport/WxH/mesh-surfaces). Returns nullptr when the scene has no meshes.
Result<std::shared_ptr<MeshSurfaceBuffers>> drawMeshSurfaces(RenderContext& context, int width,
                                                             int height);

// Binds the surface buffers and sets the mesh light for a ray-cast program
// compiled with MESH_DEPTH (shaders/mesh_composite.glsl).
void bindMeshSurfaces(const GlProgram& program, const Scene& scene,
                      const MeshSurfaceBuffers& buffers);

}  // namespace obscura
