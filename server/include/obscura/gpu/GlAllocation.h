#pragma once
// Texture storage that fails as a Result instead of leaving a broken object:
// sizes are checked against the context's limits before allocating, and
// GL_OUT_OF_MEMORY (or any error) raised by the allocation is reported with
// the request that caused it. Hostile inputs (a huge volume, a huge
// viewport) reach these calls, so they must never end in an abort.
#include <string>

#include <glm/vec3.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"

namespace obscura {

// A GL_TEXTURE_2D of one level; `who` opens the error message ("Class::method()").
Result<GlTexture> allocateTexture2D(GLenum internalFormat, int width, int height,
                                    const std::string& who);
// A GL_TEXTURE_3D of `levels` levels.
Result<GlTexture> allocateTexture3D(GLenum internalFormat, glm::ivec3 dims, int levels,
                                    const std::string& who);
// How the ray casters sample a volume texture (scalars, gradients, brick
// atlas): trilinear, clamped to the edge texels on every axis.
void setTrilinearClampToEdge(const GlTexture& texture);

// Empties the GL error queue (errors of earlier calls are not ours), then
// after an allocation: an error naming `what` when the queue is not empty,
// GL_OUT_OF_MEMORY first.
void clearGlErrors();
Status glAllocationStatus(const std::string& who, const std::string& what);
// Empties the error queue; true when it held GL_OUT_OF_MEMORY (other errors
// are left to the debug log: they are bugs, not resource limits).
bool glRanOutOfMemory();

}  // namespace obscura
