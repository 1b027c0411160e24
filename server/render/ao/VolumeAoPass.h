#pragma once
// The frame of vao and vct (birger2012, docs/methods/vao.md): the shared
// ray cast with a first-hit hook (shaders/vao_ao.glsl) that marches AO rays
// or cones through the opacity volume and writes an AO buffer, the
// bilateral blur of that buffer, and the composite C V + (1 - A) bg.
#include <string>

#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/RenderMethod.h"

namespace obscura {

enum class VolumeAoKind { Rays, Cones };

struct VolumeAoSettings {
    VolumeAoKind kind = VolumeAoKind::Rays;
    int directions = 16;          // rays or cones
    int steps = 12;               // per ray (Rays)
    double distanceVoxels = 12;   // R
    double offsetVoxels = 0;      // origin offset along the normal, voxels
    double apertureDegrees = 60;  // full cone angle (Cones)
    double coneStep = 0.5;        // step / cone diameter (Cones)
    int factor = 1;               // opacity-volume voxels per texel; 0: auto (from the image)
    bool cosine = false;
    bool attenuated = false;     // Eq. 3's tau: occlusion weighted by 1 - distance / R
    bool countSamples = false;   // AO work counters as frame stats (one readback)
    bool skipEmpty = true;       // AO rays leap over empty bricks (Rays)
    int blurRadius = 2;          // pixels
    double blurDepthVoxels = 2;  // depth sigma
    double threshold = 0.5;
    double strength = 1.0;
    bool outputAo = false;
    bool phong = false;
};

// Reads the settings shared by vao and vct from the method's parameters.
VolumeAoSettings readCommonAoSettings(const ParameterValues& v);
// Parameter specs shared by vao and vct (distance ... lighting).
std::vector<ParameterSpec> commonAoParameters(int defaultBlurRadius);
std::vector<StructureDeclaration> volumeAoStructures(bool mipmapped);
// The cache key of the opacity volume a frame of `scene` uses (tests look it up).
std::string volumeAoOpacityKey(const Scene& scene, int factor, bool mipmapped);

Status drawVolumeAo(RenderContext& context, FrameTarget& target, const VolumeAoSettings& s);

}  // namespace obscura
