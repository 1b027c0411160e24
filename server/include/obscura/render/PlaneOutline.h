#pragma once
// Where a slice view's plane lies in the 3D view (docs/mpr.md section 10):
// the part of the view's image rectangle inside the volume box, as a
// convex polygon in the 3D renderer's local frame (mm, index axes, origin
// at the box centre; Scene::boxSize()), for the renderer's outline overlay.
#include <vector>

#include <glm/glm.hpp>

#include "obscura/render/ViewPlane.h"
#include "obscura/volume/VolumeGeometry.h"

namespace obscura {

// Patient mm -> the renderer's local frame: voxel index i has its centre
// at (i + 0.5) * spacing - size / 2 (index space is affine in patient space).
glm::dvec3 localFromPatient(const VolumeGeometry& volume, glm::dvec3 patient);

// The image rectangle of `slice` clipped to the volume box (the grid's
// outer faces): 3 to 10 vertices in order around the polygon, or none when
// the plane misses the box. Sutherland-Hodgman clipping of the rectangle
// against the box's six faces in index space (Sutherland & Hodgman,
// "Reentrant polygon clipping", CACM 17(1), 1974).
std::vector<glm::vec3> planeOutlineInVolume(const VolumeGeometry& volume,
                                            const SliceGeometry& slice);

}  // namespace obscura
