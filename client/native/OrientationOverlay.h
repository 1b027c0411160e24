#pragma once
// Draws the orientation cube (bottom-left corner) and the edge labels over
// the 3D image with an ImGui draw list; the math is OrientationCube's.
#include "OrientationCube.h"

struct ImDrawList;

namespace obscura::native {

// area: the image's rectangle in ImGui coordinates (x, y of its top-left).
void drawOrientationOverlay(ImDrawList& list, float x, float y, float width, float height,
                            const Mat3d& screenFromPatient);

}  // namespace obscura::native
