// Box sums from summed-area tables S(i) = sum of the input over [0, i]
// (inclusive), by inclusion-exclusion over the box corners: 8 fetches in
// 3D (diaz2010 Fig. 14), 4 in 2D (Fig. 2). The tables hold sums modulo
// 2^32 and so does this arithmetic: the result is exact whenever the true
// box sum is below 2^32, however large the table's own entries grew.

#ifdef SAT_LOOKUP_3D
// The density table (DSAT3D), read as an image: on llvmpipe imageLoad costs
// about a third of a texelFetch from a usampler3D (no sampler state, no mip
// addressing), measured as dsat3d's frame overhead 25% -> 14% over phong.
// An image load outside the image returns 0 (GL 4.5 section 8.26, "invalid
// image loads"), which is exactly S(-1, ., .) = 0, so no bounds test.
layout(binding = IMAGE_SAT, r32ui) uniform readonly restrict uimage3D uDensitySat;

uint satAt3(ivec3 i) { return imageLoad(uDensitySat, i).r; }

// Sum over the inclusive box [lo, hi], clipped to the table (outside counts 0).
uint satBoxSum3(ivec3 lo, ivec3 hi, ivec3 dims) {
    lo = max(lo, ivec3(0));
    hi = min(hi, dims - 1);
    if (any(greaterThan(lo, hi))) return 0u;
    ivec3 a = lo - 1;
    return satAt3(hi) - satAt3(ivec3(a.x, hi.y, hi.z)) - satAt3(ivec3(hi.x, a.y, hi.z)) -
           satAt3(ivec3(hi.x, hi.y, a.z)) + satAt3(ivec3(a.x, a.y, hi.z)) +
           satAt3(ivec3(a.x, hi.y, a.z)) + satAt3(ivec3(hi.x, a.y, a.z)) - satAt3(a);
}
#endif

uvec2 satAt2(usampler2D table, ivec2 i) {
    return any(lessThan(i, ivec2(0))) ? uvec2(0u) : texelFetch(table, i, 0).rg;
}

uvec2 satBoxSum2(usampler2D table, ivec2 lo, ivec2 hi, ivec2 size) {
    lo = max(lo, ivec2(0));
    hi = min(hi, size - 1);
    if (any(greaterThan(lo, hi))) return uvec2(0u);
    ivec2 a = lo - 1;
    return satAt2(table, hi) - satAt2(table, ivec2(a.x, hi.y)) - satAt2(table, ivec2(hi.x, a.y)) +
           satAt2(table, a);
}
