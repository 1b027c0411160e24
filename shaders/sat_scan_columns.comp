#version 450 core
// Inclusive prefix sums along y (2D, 3D) or z (3D), in place: the second and
// third separable passes of a summed-area table. One thread per column,
// neighbouring threads on neighbouring x, so every step of the sequential
// scan is one coalesced row access across the workgroup. Modulo 2^32 like
// sat_scan_rows.comp.
#include "common_bindings.glsl"

layout(local_size_x = 64) in;

uniform ivec3 uDims;
uniform int uAxis;  // 1: y, 2: z

#ifdef SAT_3D
layout(binding = IMAGE_SAT, r32ui) uniform restrict uimage3D uSat;
#else
layout(binding = IMAGE_VOM_SAT, rg32ui) uniform restrict uimage2D uSat;
// A band of the image, rows [uFirstRow, uDims.y): the scan starts there, and
// the row below it reads as zero, so box sums inside the band are exact
// (modulo 2^32, whatever the origin) without the rows outside.
uniform int uFirstRow;
#endif

void main() {
    const int x = int(gl_GlobalInvocationID.x);
    const int other = int(gl_WorkGroupID.y);
    if (x >= uDims.x) return;
#ifdef SAT_3D
    const int length = uAxis == 1 ? uDims.y : uDims.z;
    uint running = 0u;
    for (int i = 0; i < length; ++i) {
        ivec3 c = uAxis == 1 ? ivec3(x, i, other) : ivec3(x, other, i);
        running += imageLoad(uSat, c).x;
        imageStore(uSat, c, uvec4(running, 0u, 0u, 0u));
    }
#else
    uvec2 running = uvec2(0u);
    if (uFirstRow > 0) imageStore(uSat, ivec2(x, uFirstRow - 1), uvec4(0u));
    for (int y = uFirstRow; y < uDims.y; ++y) {
        ivec2 c = ivec2(x, y);
        running += imageLoad(uSat, c).xy;
        imageStore(uSat, c, uvec4(running, 0u, 0u));
    }
#endif
}
