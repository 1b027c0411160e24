// DSAT3D ambient occlusion at the first hit (diaz2010 section 5.3, METHODS.md
// section 2), included by raycast.frag; empty unless SHADING_DSAT3D.
// The table holds sums of the TF-independent quantised scalar, so a TF
// change costs no rebuild: the TF is applied to the octant AVERAGES D_i
// (Eq. 12), which is the method's approximation (exact only where the
// density is homogeneous inside each octant).
#ifdef SHADING_DSAT3D
#include "sat_lookup.glsl"

layout(binding = BINDING_DENSITY_SAT) uniform usampler3D uDensitySat;
// TF opacity per reference step (1 voxel), the "Opacity" of Eq. 12.
layout(binding = BINDING_AO_TRANSFER_FUNCTION) uniform sampler1D uAoTransfer;
uniform ivec3 uSatDims;
uniform int uAoRadius;          // octant edge r, voxels
uniform float uSatQuantMax;     // 255 or 65535: quantised value of texel 1.0
uniform float uInvOctantVoxels; // 1 / r^3
uniform float uAoMinDark;       // Eq. 13 "minimum dark"
uniform float uAoStrength;      // k
uniform vec3 uAoColor;          // vicinity colour of Eq. 14
uniform int uAoNormalWeighted;  // 1: weight octants facing the outward normal
uniform int uAoSubtract;        // 1: Eq. 14 F = RC - dark * colour; 0: F = RC (1 - dark * colour)
uniform float uAoPath;          // voxels of path an octant's opacity is taken over (1: Eq. 12)

// Opacity(D) of Eq. 12: the TF's opacity per voxel, optionally over a path
// of uAoPath voxels through the octant's mean density, 1 - (1 - a)^L (an
// extension: a per-voxel opacity alone ignores that an octant is r voxels deep).
float aoOpacity(float f) {
    float u = (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize;
    float a = texture(uAoTransfer, u).a;
    return 1.0 - pow(max(1.0 - a, 0.0), uAoPath);
}

// Outward normal at p (dense -> less dense) from the local gradient: the
// precomputed one under Phong, central differences of the scalar otherwise.
vec3 dsat3dNormal(vec3 p) {
#ifdef SHADING_PHONG
    vec3 g = texture(uVolume, p).rgb - 0.5;
#else
    vec3 e = 1.0 / vec3(uSatDims);
    vec3 g = vec3(texture(uVolume, p + vec3(e.x, 0, 0)).r - texture(uVolume, p - vec3(e.x, 0, 0)).r,
                  texture(uVolume, p + vec3(0, e.y, 0)).r - texture(uVolume, p - vec3(0, e.y, 0)).r,
                  texture(uVolume, p + vec3(0, 0, e.z)).r - texture(uVolume, p - vec3(0, 0, e.z)).r);
#endif
    return dot(g, g) > 1e-12 ? -normalize(g) : vec3(0.0);
}

// Occlusion in [0,1] at p (texture space) from the 8 octant cubes of edge r
// that meet at p: Occlusion = sqrt(sum_i w_i Opacity(D_i) / sum_i w_i),
// w_i = 1 (Eq. 12), or (an extension) the cosine between octant i's
// diagonal and the outward normal, so octants behind the surface do not
// count, as in the reference's hemisphere.
// The 8 boxes' corners lie on a 3x3x3 lattice (c - r, c, c + r per axis,
// clipped to the table), so 27 fetches serve all 8 box sums instead of 64.
// Inclusion-exclusion over the clipped lattice gives 0 for a box that
// lies outside the volume, and sums modulo 2^32 like satBoxSum3.
float dsat3dOcclusion(vec3 p) {
    ivec3 c = clamp(ivec3(floor(p * vec3(uSatDims) - 0.5)), ivec3(-1), uSatDims - 1);
    ivec3 lattice[3] = ivec3[3](max(c - uAoRadius, ivec3(-1)), c,
                                min(c + uAoRadius, uSatDims - 1));
    uint S[27];
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                S[(k * 3 + j) * 3 + i] =
                    satAt3(uDensitySat, ivec3(lattice[i].x, lattice[j].y, lattice[k].z));
    vec3 n = uAoNormalWeighted != 0 ? dsat3dNormal(p) : vec3(0.0);
    bool oriented = dot(n, n) > 0.0;
    float sum = 0.0;
    float weights = 0.0;
    for (int o = 0; o < 8; ++o) {
        // Octant o spans lattice cells (x, x+1) etc.: x = 0 below c, 1 above.
        int x = o & 1, y = (o >> 1) & 1, z = (o >> 2) & 1;
        int i0 = (z * 3 + y) * 3 + x;  // corner (x, y, z) of the lattice
        uint boxSum = S[i0 + 13] - S[i0 + 12] - S[i0 + 10] - S[i0 + 4] + S[i0 + 9] + S[i0 + 3] +
                      S[i0 + 1] - S[i0];
        ivec3 extent = max(ivec3(lattice[x + 1].x - lattice[x].x, lattice[y + 1].y - lattice[y].y,
                                 lattice[z + 1].z - lattice[z].z),
                           ivec3(0));
        // Outside the volume is empty space, not density 0 (which a TF may
        // make opaque): average over the part inside, weighted by its share.
        float inside = float(extent.x * extent.y * extent.z);
        float share = inside * uInvOctantVoxels;
        float mean = inside > 0.0 ? float(boxSum) / (inside * uSatQuantMax) : 0.0;
        float density = mean * uValueScale + uValueBias;
        vec3 s = vec3(x * 2 - 1, y * 2 - 1, z * 2 - 1);
        float w = oriented ? max(dot(n, s) * 0.57735027, 0.0) : 1.0;
        sum += w * share * aoOpacity(density);
        weights += w;
    }
    return sqrt(sum / max(weights, 1e-6));
}

// Eq. 13 and 14 on the composited colour (premultiplied, before the
// background is added, as the reference's C V(x)).
vec3 dsat3dShade(vec3 rgb, vec3 p) {
    float dark = uAoStrength * smoothstep(uAoMinDark, 0.99, dsat3dOcclusion(p));
    return uAoSubtract != 0 ? max(rgb - dark * uAoColor, vec3(0.0))
                            : rgb * clamp(1.0 - dark * uAoColor, 0.0, 1.0);
}
#endif
