#version 450 core
// Box sums from a summed-area table through sat_lookup.glsl, the code the
// renderers use, for tests that check them against CPU sums
// (tests/gl/SatGLTest.cpp). Box k: boxes[2k] = lo, boxes[2k+1] = hi (inclusive).
#include "common_bindings.glsl"
#ifdef SAT_3D
#define SAT_LOOKUP_3D 1  // the table bound read-only at image unit IMAGE_SAT
#endif
#include "sat_lookup.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Boxes { ivec4 boxes[]; };
layout(std430, binding = 1) writeonly buffer Sums { uvec2 sums[]; };
uniform int uCount;

#ifndef SAT_3D
layout(binding = BINDING_VOM_SAT) uniform usampler2D uTable;
#endif

void main() {
    int k = int(gl_GlobalInvocationID.x);
    if (k >= uCount) return;
    ivec4 lo = boxes[2 * k];
    ivec4 hi = boxes[2 * k + 1];
#ifdef SAT_3D
    sums[k] = uvec2(satBoxSum3(lo.xyz, hi.xyz, imageSize(uDensitySat)), 0u);
#else
    sums[k] = satBoxSum2(uTable, lo.xy, hi.xy, textureSize(uTable, 0));
#endif
}
