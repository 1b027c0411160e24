#version 450 core
// Inclusive prefix sums along x, the first of the separable passes of a
// summed-area table (diaz2010 section 5.4: SX, then SY, then SZ). One
// workgroup per line: each of the LOCAL threads scans a contiguous segment
// sequentially, the segment totals are scanned in shared memory, and each
// thread adds its offset in a second sweep. Work-efficient (two reads and
// one write per element) and the whole line stays in one workgroup's cache.
// Arithmetic is modulo 2^32: a box sum from the table is exact whenever the
// true box sum fits in 32 bits (Eq. 9 bit growth, docs/methods/dsat3d.md).
// SAT_SEQUENTIAL_ROWS: one thread per line instead (for CPU rasterisers,
// see server/render/sat/ScanSchedule.h).
// SAT_3D: reads the quantised scalar volume, writes r32ui (DSAT3D); with
//         SAT_VALUE_MAP it sums a value per quantised scalar from a buffer.
// else:   scans in place an rg32ui 2D image (VOM: depth sum, count).
#include "common_bindings.glsl"

#define LOCAL 64
layout(local_size_x = LOCAL) in;

uniform int uLength;  // elements per line

#ifdef SAT_3D
layout(binding = IMAGE_SAT, r32ui) uniform restrict uimage3D uSat;
layout(binding = BINDING_VOLUME) uniform sampler3D uSource;
uniform float uQuantMax;  // 255 (8-bit texture) or 65535 (16-bit)
#ifdef SAT_SEQUENTIAL_ROWS
uniform int uRows;  // lines per z slice
ivec3 lineCoord(int x) { return ivec3(x, gl_GlobalInvocationID.x, gl_WorkGroupID.y); }
#else
ivec3 lineCoord(int x) { return ivec3(x, gl_WorkGroupID.x, gl_WorkGroupID.y); }
#endif
#ifdef SAT_VALUE_MAP
// The value summed per quantised scalar (DensitySat.h's SatValueMap).
layout(std430, binding = SSBO_SAT_VALUE_MAP) readonly buffer SatValueMap { uint gValueMap[]; };
#endif
uvec2 loadSource(int x) {
    // Unorm texels are exact multiples of 1/qmax: round() recovers the integer.
    float t = texelFetch(uSource, lineCoord(x), 0).r;
    uint q = uint(round(t * uQuantMax));
#ifdef SAT_VALUE_MAP
    return uvec2(gValueMap[q], 0u);
#else
    return uvec2(q, 0u);
#endif
}
void storeSum(int x, uvec2 v) { imageStore(uSat, lineCoord(x), uvec4(v.x, 0u, 0u, 0u)); }
#else
layout(binding = IMAGE_VOM_SAT, rg32ui) uniform restrict uimage2D uSat;
uniform int uFirstRow;  // a band of the image: its first row (0: all)
#ifdef SAT_SEQUENTIAL_ROWS
uniform int uRows;
ivec2 lineCoord(int x) { return ivec2(x, int(gl_GlobalInvocationID.x) + uFirstRow); }
#else
ivec2 lineCoord(int x) { return ivec2(x, int(gl_WorkGroupID.x) + uFirstRow); }
#endif
uvec2 loadSource(int x) { return imageLoad(uSat, lineCoord(x)).xy; }
void storeSum(int x, uvec2 v) { imageStore(uSat, lineCoord(x), uvec4(v, 0u, 0u)); }
#endif

shared uvec2 sScan[LOCAL];

#ifdef SAT_SEQUENTIAL_ROWS
// One thread per line, scanning it alone: the cheapest schedule for a CPU
// rasteriser (llvmpipe), where a workgroup's barriers cost more than the
// strided accesses that make it a poor choice on a GPU.
void main() {
    if (int(gl_GlobalInvocationID.x) >= uRows) return;
    uvec2 running = uvec2(0u);
    for (int x = 0; x < uLength; ++x) {
        running += loadSource(x);
        storeSum(x, running);
    }
}
#else
void main() {
    const uint lane = gl_LocalInvocationID.x;
    const int segment = (uLength + LOCAL - 1) / LOCAL;
    const int begin = int(lane) * segment;
    const int end = min(begin + segment, uLength);

    uvec2 total = uvec2(0u);
    for (int x = begin; x < end; ++x) total += loadSource(x);
    sScan[lane] = total;
    barrier();
    // Hillis-Steele inclusive scan of the LOCAL segment totals.
    for (uint d = 1u; d < uint(LOCAL); d <<= 1u) {
        uvec2 add = lane >= d ? sScan[lane - d] : uvec2(0u);
        barrier();
        sScan[lane] += add;
        barrier();
    }
    // Every thread has read its own source elements before any write, so
    // the in-place 2D variant is safe: each element belongs to one thread.
    uvec2 running = sScan[lane] - total;
    for (int x = begin; x < end; ++x) {
        running += loadSource(x);
        storeSum(x, running);
    }
}
#endif
