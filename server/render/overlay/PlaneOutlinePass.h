#pragma once
// Draws Scene::planeOutlines over the frame a method has drawn, for every
// method (docs/mpr.md section 10): each polygon edge a quad of about two
// pixels, in the outline's colour, weighted by the volume's transmittance
// in front of it (shaders/outline_occluded.frag). Confined to the scene's
// band of rows, so frames drawn in slices match frames drawn whole.
#include <span>

#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/Scene.h"

namespace obscura {

inline constexpr std::size_t MAX_PLANE_OUTLINES = 16;
inline constexpr std::size_t MAX_OUTLINE_VERTICES = 16;

// At most MAX_PLANE_OUTLINES outlines of 3..MAX_OUTLINE_VERTICES finite
// vertices within 1e6 mm and colours in [0, 1].
Status validatePlaneOutlines(std::span<const PlaneOutline> outlines);

// The quads' vertices: per vertex the window pixel (x, y, origin
// bottom-left), the edge's two ends and the colour: 11 floats. Edges
// behind the camera are cut at its near plane; pixels are clipped to a
// margin around the viewport so no coordinate grows without bound.
std::vector<float> outlineQuadVertices(const Scene& scene, float halfWidthPx);

Status drawPlaneOutlines(RenderContext& context, FrameTarget& target);

}  // namespace obscura
