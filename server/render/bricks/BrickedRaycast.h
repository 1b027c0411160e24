#pragma once
// The ray cast of emission-absorption and phong on a bricked volume
// (Scene::bricked; docs/large-volumes.md, "Rendering bricked volumes"):
// raycast.frag with VOLUME_BRICKED, sampling through the brick pool at the
// frame's level, gradients on the fly for phong. Sets the frame's stats
// brickLevel, bricksMissing, bricksPending, bricksUploaded, bricksResident,
// brickSlots, brickEvictions, and `samples`/`converged` so that the render
// service refines it like a progressive frame until no brick is missing.
#include "obscura/render/RenderContext.h"
#include "obscura/render/Scene.h"
#include "render/RaycastPass.h"

namespace obscura {

class BrickedVolume;

// The coarsest level whose voxels are no larger than a pixel where the
// volume is nearest the camera (0 when the camera is inside it).
int footprintLevel(const Scene& scene, const BrickedVolume& volume);

Status drawBrickedRaycast(RenderContext& context, FrameTarget& target, bool lit,
                          const PhongParameters& phong);

}  // namespace obscura
