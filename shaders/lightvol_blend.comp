#version 450 core
// `lightvol`: blends the propagations along the two largest faces,
// S = a0 * I0 + a1 * I1 (ropinski2010 section 4.2), so the illumination
// changes smoothly when the principal axis flips. Writes into I1 in place.
#include "common_bindings.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = BINDING_LIGHTVOL_PREVIOUS) uniform sampler3D uPrincipal;  // I0
layout(binding = IMAGE_LIGHTVOL, rgba16f) uniform image3D uBlended;        // I1 in, S out

uniform ivec3 uDims;
uniform float uWeightPrincipal;  // a0; a1 = 1 - a0

void main() {
    ivec3 voxel = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(voxel, uDims))) return;
    vec4 principal = texelFetch(uPrincipal, voxel, 0);
    vec4 second = imageLoad(uBlended, voxel);
    imageStore(uBlended, voxel, mix(second, principal, uWeightPrincipal));
}
