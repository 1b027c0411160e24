#pragma once
// The ray march's loop counters (RAYCAST_COUNT_SAMPLES in raycast.frag),
// shared by the unbricked and the bricked ray cast: a buffer zeroed and
// bound before the draw, read back after it as the frame's stats
// `rayIterations` (iterations summed over the image) and
// `rayIterationsMax` (the most of one ray).
#include "obscura/gpu/GlObjects.h"
#include "obscura/render/RenderContext.h"

namespace obscura {

GlBuffer bindRayCounters();
void readRayCounters(RenderContext& context, const GlBuffer& counters);

}  // namespace obscura
