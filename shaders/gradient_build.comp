#version 450 core
// Packs the central-difference gradient of f and the stored scalar into one
// RGBA texel, so Phong shading costs one fetch per sample instead of seven.
// xyz = gradient of f per voxel step (index space) + 0.5, in [0,1] because
// a central difference of a [0,1] field is at most 0.5 per component;
// w = the stored (not rescaled) texture value.
#include "common_bindings.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 4) in;
layout(binding = BINDING_VOLUME) uniform sampler3D uVolume;
#ifdef GRADIENT_RGBA16
layout(binding = IMAGE_GRADIENT_OUT, rgba16) uniform writeonly image3D uGradient;
#else
layout(binding = IMAGE_GRADIENT_OUT, rgba8) uniform writeonly image3D uGradient;
#endif
uniform ivec3 uDims;
uniform float uValueScale;  // stored value -> f
uniform ivec3 uOrigin;      // the first voxel of the box dispatched (GradientBuild)

float at(ivec3 p) { return texelFetch(uVolume, clamp(p, ivec3(0), uDims - 1), 0).r; }

void main() {
    ivec3 p = uOrigin + ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(p, uDims))) return;
    vec3 g = vec3(at(p + ivec3(1, 0, 0)) - at(p - ivec3(1, 0, 0)),
                  at(p + ivec3(0, 1, 0)) - at(p - ivec3(0, 1, 0)),
                  at(p + ivec3(0, 0, 1)) - at(p - ivec3(0, 0, 1))) * (0.5 * uValueScale);
    imageStore(uGradient, p, vec4(clamp(g + 0.5, 0.0, 1.0), at(p)));
}
