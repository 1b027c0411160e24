// DSAT3D ambient occlusion at the first hit (diaz2010 section 5.3,
// docs/methods/dsat3d.md), included by raycast.frag; empty unless SHADING_DSAT3D.
// The table holds sums of the TF-independent quantised scalar, so a TF
// change costs no rebuild: the TF is applied to the octant AVERAGES D_i
// (Eq. 12), which is the method's approximation (exact only where the
// density is homogeneous inside each octant). table=opacity sums the TF's
// opacity per voxel instead (DSAT3D_OPACITY_TABLE), rebuilt per TF.
#ifdef SHADING_DSAT3D
#define SAT_LOOKUP_3D 1  // uDensitySat: the table, read-only image at IMAGE_SAT
#include "sat_lookup.glsl"

// Opacity(D) of Eq. 12 per table entry of f, one channel, already taken
// over a path of one voxel or of r (opacityOver; Dsat3dMethod.cpp).
layout(binding = BINDING_AO_TRANSFER_FUNCTION) uniform sampler1D uAoOpacity;
uniform ivec3 uSatDims;
uniform ivec3 uAoRadius;        // octant edge per axis, voxels (cubes in mm: octantShape)
uniform float uSatQuantMax;     // 255 or 65535: quantised value of texel 1.0
uniform float uInvOctantVoxels; // 1 / (r_x r_y r_z)
uniform float uAoMinDark;       // Eq. 13 "minimum dark"
uniform float uAoStrength;      // k
uniform vec3 uAoColor;          // vicinity colour of Eq. 14
uniform int uAoNormalWeighted;  // 1: weight octants facing the outward normal
uniform int uAoSubtract;        // 1: Eq. 14 F = RC - dark * colour; 0: F = RC (1 - dark * colour)

// Opacity(D) of Eq. 12: the TF's opacity per voxel, optionally over a path
// of r voxels through the octant's mean density, 1 - (1 - a)^r (an
// extension: a per-voxel opacity alone ignores that an octant is r voxels
// deep). The table has the path baked in, so this is one single-channel
// lookup (the RGBA table plus pow() per octant cost ~8% of a phong frame).
float aoOpacity(float f) {
    float u = (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize;
    return texture(uAoOpacity, u).r;
}

// Outward normal at p (dense -> less dense) from the local gradient: the
// precomputed one under Phong, central differences of the scalar otherwise.
vec3 dsat3dNormal(vec3 p) {
#ifdef SHADING_PHONG
    vec3 g = volumeGradient(p);
#else
    vec3 e = 1.0 / vec3(textureSize(uVolume, 0));  // a voxel, whatever the table's level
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
// clipped to the table), so 27 fetches serve all 8 box sums instead of 64;
// the sums come out of separable differences along x, y, z. Written
// without loops or arrays: dynamic indexing spills to memory on llvmpipe.
// Sums are modulo 2^32 like satBoxSum3; a box outside the volume sums to 0.
ivec3 gLatticeLo;
ivec3 gLatticeMid;
ivec3 gLatticeHi;

// x-octant sums (below, above c) of the column at lattice (y, z).
uvec2 dsat3dRow(int y, int z) {
    uvec3 s = uvec3(satAt3(ivec3(gLatticeLo.x, y, z)),
                    satAt3(ivec3(gLatticeMid.x, y, z)),
                    satAt3(ivec3(gLatticeHi.x, y, z)));
    return s.yz - s.xy;
}

// xy-octant sums of the slab below lattice z: (x-,y-), (x+,y-), (x-,y+), (x+,y+).
uvec4 dsat3dSlab(int z) {
    uvec2 a0 = dsat3dRow(gLatticeLo.y, z);
    uvec2 a1 = dsat3dRow(gLatticeMid.y, z);
    uvec2 a2 = dsat3dRow(gLatticeHi.y, z);
    return uvec4(a1 - a0, a2 - a1);
}

vec4 aoOpacity4(vec4 f) {
    return vec4(aoOpacity(f.x), aoOpacity(f.y), aoOpacity(f.z), aoOpacity(f.w));
}

// Opacity of an octant from the mean of what the table sums over its inside
// voxels: Opacity(mean density) of Eq. 12, or with DSAT3D_OPACITY_TABLE
// (table=opacity: the table sums each voxel's opacity) that mean itself, the
// mean of the opacity. Through a steep TF ramp the two differ most: an
// octant whose mean density is just above the ramp is opaque, just below
// transparent, which draws blotches where the mean crosses it.
vec4 octantOpacity(vec4 mean) {
#ifdef DSAT3D_OPACITY_TABLE
    return mean;
#else
    return aoOpacity4(mean * uValueScale + uValueBias);
#endif
}

// The 8 octant sums of lattice centre c (the octants split between voxels
// c and c + 1 per axis) and their voxel counts inside the volume: outside is
// empty space, not density 0 (which a TF may make opaque), so each octant's
// mean is over its inside part and its opacity is weighted by that share.
struct Dsat3dOctants {
    vec4 sumBelow;  // octants with z below the split, xy order as dsat3dSlab
    vec4 sumAbove;
    vec4 insideBelow;
    vec4 insideAbove;
};

Dsat3dOctants dsat3dOctants(ivec3 c) {
    gLatticeLo = max(c - uAoRadius, ivec3(-1));
    gLatticeMid = c;
    gLatticeHi = min(c + uAoRadius, uSatDims - 1);
    uvec4 mid = dsat3dSlab(c.z);
    Dsat3dOctants o;
    o.sumBelow = vec4(mid - dsat3dSlab(gLatticeLo.z));  // exact mod 2^32, then to float
    o.sumAbove = vec4(dsat3dSlab(gLatticeHi.z) - mid);
    vec3 below = vec3(c - gLatticeLo);
    vec3 above = vec3(gLatticeHi - c);
    vec4 xy = vec4(below.x * below.y, above.x * below.y, below.x * above.y, above.x * above.y);
    o.insideBelow = xy * below.z;
    o.insideAbove = xy * above.z;
    return o;
}

// Along the thick axis of anisotropic data (DSAT3D_LERP_AXIS, a shader
// variant: llvmpipe runs both sides of a branch on a uniform) the split
// follows p continuously: the octants of the two lattice centres around p
// are blended linearly, which is the box sum of the piecewise-constant
// density over octants with fractional faces. Snapped to whole voxels
// (2.4 mm slices: a quarter of a 4-voxel octant per step), the occlusion
// jumps at every slice and draws stripes and blocks on surfaces.
float dsat3dOcclusion(vec3 p) {
    vec3 x = p * vec3(uSatDims);
    ivec3 c = clamp(ivec3(floor(x - 0.5)), ivec3(-1), uSatDims - 1);
    Dsat3dOctants o;
#if defined(DSAT3D_LERP_ALL)
    // Every axis (octantFaces=continuous-all): the 8 lattice centres around
    // p blended trilinearly, 8 x 27 fetches.
    {
        ivec3 c0 = ivec3(floor(x)) - 1;
        vec3 f = clamp(x - floor(x), 0.0, 1.0);
        o = Dsat3dOctants(vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
        for (int i = 0; i < 8; ++i) {
            ivec3 d = ivec3(i & 1, (i >> 1) & 1, i >> 2);
            vec3 t = mix(1.0 - f, f, vec3(d));
            float w = t.x * t.y * t.z;
            Dsat3dOctants n = dsat3dOctants(clamp(c0 + d, ivec3(-1), uSatDims - 1));
            o.sumBelow += w * n.sumBelow;
            o.sumAbove += w * n.sumAbove;
            o.insideBelow += w * n.insideBelow;
            o.insideAbove += w * n.insideAbove;
        }
    }
#elif !defined(DSAT3D_LERP_AXIS)
    o = dsat3dOctants(c);
#else
    {
        ivec3 e = ivec3(equal(ivec3(0, 1, 2), ivec3(DSAT3D_LERP_AXIS)));
        float xa = dot(x, vec3(e));
        // The split between voxels k - 1 and k lies at texel coordinate k.
        ivec3 c0 = clamp(c * (1 - e) + e * (int(floor(xa)) - 1), ivec3(-1), uSatDims - 1);
        ivec3 c1 = min(c0 + e, uSatDims - 1);
        float f = clamp(xa - floor(xa), 0.0, 1.0);
        Dsat3dOctants o0 = dsat3dOctants(c0);
        Dsat3dOctants o1 = dsat3dOctants(c1);
        o.sumBelow = mix(o0.sumBelow, o1.sumBelow, f);
        o.sumAbove = mix(o0.sumAbove, o1.sumAbove, f);
        o.insideBelow = mix(o0.insideBelow, o1.insideBelow, f);
        o.insideAbove = mix(o0.insideAbove, o1.insideAbove, f);
    }
#endif
    vec4 meanBelow = o.sumBelow / max(o.insideBelow * uSatQuantMax, vec4(1.0));
    vec4 meanAbove = o.sumAbove / max(o.insideAbove * uSatQuantMax, vec4(1.0));
    vec4 occBelow = o.insideBelow * uInvOctantVoxels * octantOpacity(meanBelow);
    vec4 occAbove = o.insideAbove * uInvOctantVoxels * octantOpacity(meanAbove);

    vec4 wBelow = vec4(1.0);
    vec4 wAbove = vec4(1.0);
    if (uAoNormalWeighted != 0) {
        vec3 n = dsat3dNormal(p);
        if (dot(n, n) > 0.0) {
            vec4 sx = vec4(-1.0, 1.0, -1.0, 1.0);
            vec4 sy = vec4(-1.0, -1.0, 1.0, 1.0);
            vec4 xyDot = n.x * sx + n.y * sy;
            wBelow = max((xyDot - n.z) * 0.57735027, vec4(0.0));
            wAbove = max((xyDot + n.z) * 0.57735027, vec4(0.0));
        }
    }
    float sum = dot(wBelow, occBelow) + dot(wAbove, occAbove);
    float weights = dot(wBelow, vec4(1.0)) + dot(wAbove, vec4(1.0));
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
