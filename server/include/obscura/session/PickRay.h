#pragma once
// pick: the first sample along a pixel's view ray whose transfer-function
// opacity reaches a threshold, found on the CPU from the session's camera,
// viewport, volume and TF (the same ray set-up as shaders/common_ray.glsl,
// without jitter or clipping).
#include <array>
#include <cstdint>
#include <optional>

#include <glm/glm.hpp>

#include "obscura/session/ViewState.h"

namespace obscura {

struct PickHit {
    glm::vec3 world{0.0f};               // world position of the sample
    std::array<std::uint32_t, 3> voxel;  // the voxel containing it
    double value = 0.0;                  // that voxel's stored value (data units)
};

struct PickOptions {
    float opacityThreshold = 0.1f;  // TF alpha per voxel-length step
    float stepVoxels = 0.25f;       // march step, in units of the smallest spacing
};

// `pixel` is in the viewport, origin top-left. nullopt: the ray misses the
// volume or never reaches the threshold.
std::optional<PickHit> pickRay(const ViewState& state, glm::ivec2 pixel, PickOptions options = {});

}  // namespace obscura
