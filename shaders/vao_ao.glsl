// vao / vct ambient visibility at the first hit (birger2012,
// docs/methods/vao.md), included by raycast.frag; empty unless VAO_FIRST_HIT.
// V(x) = mean over directions w_j of the transmittance through the opacity
// volume from x' to x' + R w_j, x' = x + offset n (out of the own voxel),
// directions over the hemisphere
// about the outward gradient normal (the sphere where f is flat), uniform
// in solid angle as reference-ao (or cosine-weighted, Eq. 3 of the paper).
//   VAO_RAYS:  N rays, M equal steps h = R / M, jittered start,
//              T = exp(sum_j ln(1 - a(q_j)) h / dt0) (opacity correction
//              for the step), empty bricks leapt with the occupancy grid.
//   VCT_CONES: N cones of aperture 2 theta from x'; at distance
//              s the cone's radius r = s tan(theta) picks the mip level
//              log2(r / texel); step = coneStep * 2r; occlusion composited
//              front to back from the mip-averaged opacity, corrected for
//              the step (averaging opacity, not extinction, is the
//              approximation).
// Writes (V, first-hit depth, alpha, hit) to the AO buffer for the blur.
#ifdef VAO_FIRST_HIT
layout(binding = BINDING_VAO_OPACITY) uniform sampler3D uAoOpacity;
layout(binding = IMAGE_VAO_OUT, rgba32f) uniform writeonly image2D uAoOut;

uniform vec3 uAoTexScale;   // texture space p -> opacity texture coordinates
uniform vec3 uAoDims;       // scalar voxels (central differences)
uniform vec3 uAoSpacing;    // mm per voxel
uniform float uAoRefStep;   // dt0, mm: the step the opacity is for
uniform float uAoRadius;    // R, mm
uniform float uAoOffset;    // origin offset along the normal, mm (leaves the own voxel)
uniform int uAoDirections;  // N rays or cones
uniform int uAoCosine;      // 1: cosine-weighted mean
// 1: Eq. 3's distance attenuation tau (birger2012): the occlusion a sample
// at distance s adds (its opacity times the transmittance before it) is
// weighted by tau(s) = 1 - s / R, so near occluders darken more than far
// ones; 0: tau = 1 (obscurance within R, as reference-ao).
uniform int uAoAttenuated;
uniform int uAoSteps;       // M (rays)
uniform int uAoSkip;        // 1: AO rays leap over empty bricks
uniform int uAoSkipMargin;  // bricks of margin for a coarse opacity volume
uniform float uAoTanHalf;   // tan(theta) (cones)
uniform float uAoTexel;     // mm per level-0 texel (cones)
uniform float uAoMaxLevel;  // coarsest mip level
uniform float uAoConeStep;  // step / diameter
uniform int uAoMaxConeSteps;  // bound on a cone's steps (cones)
uniform float uAoMinCos;    // lowest cos(axis, n) of a direction (0 for rays)
uniform float uAoMeshOffset;  // least origin offset at a mesh surface, mm (its own voxels)

const float AO_GOLDEN_FRACTION = 0.6180339887498949;

// Work counters (VAO_COUNT_SAMPLES): opacity fetches and occupancy lookups
// of this pixel's AO rays, summed over the frame with one atomic per pixel.
#ifdef VAO_COUNT_SAMPLES
layout(std430, binding = SSBO_VAO_COUNTERS) buffer VaoCounters {
    uint gAoFetches;
    uint gAoLookups;
    uint gAoHits;
};
uint gPixelFetches = 0u;
uint gPixelLookups = 0u;
#define AO_COUNT_FETCH() (++gPixelFetches)
#define AO_COUNT_LOOKUP() (++gPixelLookups)
#else
#define AO_COUNT_FETCH()
#define AO_COUNT_LOOKUP()
#endif

float aoScalar(vec3 p) {
#ifdef SHADING_PHONG
    return volumeScalar(p);
#else
    return texture(uVolume, p).r;
#endif
}

// Outward normal (dense -> less dense) in mm^-1 like reference-ao; false
// where f is flat (|grad f| dt0 <= 1e-4 per reference step).
bool aoNormal(vec3 p, out vec3 n) {
    vec3 e = 1.0 / uAoDims;
    vec3 g = vec3(aoScalar(p + vec3(e.x, 0, 0)) - aoScalar(p - vec3(e.x, 0, 0)),
                  aoScalar(p + vec3(0, e.y, 0)) - aoScalar(p - vec3(0, e.y, 0)),
                  aoScalar(p + vec3(0, 0, e.z)) - aoScalar(p - vec3(0, 0, e.z))) *
             uValueScale / (2.0 * uAoSpacing);
    float magnitude = length(g);
    n = -g / max(magnitude, 1e-20);
    return magnitude * uAoRefStep > 1e-4;
}

// Rank-1 lattice point j of N mapped to a direction uniform in solid angle
// over the hemisphere about n (or the sphere), as reference-ao; cone axes
// keep cos(angle to n) >= uAoMinCos = sin(theta) so that no cone dips
// below the tangent plane into the surface it starts from.
vec3 aoDirection(int j, vec2 shift, bool hemisphere, vec3 n) {
    float k = float(uAoDirections);
    float u = fract((float(j) + 0.5) / k + shift.x);
    float v = fract(float(j) * AO_GOLDEN_FRACTION + shift.y);
    float z = hemisphere ? uAoMinCos + (1.0 - uAoMinCos) * u : 1.0 - 2.0 * u;
    float r = sqrt(max(1.0 - z * z, 0.0));
    float phi = 6.283185307179586 * v;
    vec3 local = vec3(r * cos(phi), r * sin(phi), z);
    if (!hemisphere) return local;
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 b1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 b2 = vec3(b, s + n.y * n.y * a, -n.y);
    return local.x * b1 + local.y * b2 + local.z * n;
}

// What the primary rays see is also what occludes (as reference-ao).
bool aoInsideMedium(vec3 q) {
    if (any(lessThan(q, uClipMin)) || any(greaterThan(q, uClipMax))) return false;
    return dot(uClipPlane.xyz, uClipPlane.xyz) == 0.0 ||
           dot(uClipPlane.xyz, q) + uClipPlane.w >= 0.0;
}

bool aoInsideBox(vec3 q) {
    return all(greaterThanEqual(q, vec3(0.0))) && all(lessThanEqual(q, vec3(1.0)));
}

// Distance (mm) from q along dir (texture space per mm) to the exit of the
// cube of bricks of Chebyshev radius radius-1 around q's brick.
float aoBrickCubeExit(vec3 q, vec3 dir, int radius) {
    vec3 brick = clamp(floor(q * uBrickScale), vec3(0.0), vec3(uBrickGrid - 1));
    vec3 lo = brick - float(radius - 1);
    vec3 hi = brick + float(radius);
    vec3 db = dir * uBrickScale;
    vec3 ob = q * uBrickScale;
    vec3 t = max((lo - ob) / db, (hi - ob) / db);
    return max(min(min(t.x, t.y), t.z), 0.0);
}

// Distance (mm) from q along dir to where it enters the volume box (0 when
// inside, 1e30 when it misses): a mesh outside the box starts its AO rays
// outside, and the box is convex, so leaving it still ends a ray.
float aoBoxEntry(vec3 q, vec3 dir) {
    vec3 inv = 1.0 / dir;
    vec3 t0 = (vec3(0.0) - q) * inv;
    vec3 t1 = (vec3(1.0) - q) * inv;
    vec3 lo = min(t0, t1);
    vec3 hi = max(t0, t1);
    float enter = max(max(max(lo.x, lo.y), lo.z), 0.0);
    float leave = min(min(hi.x, hi.y), hi.z);
    return enter <= leave ? enter : 1e30;
}

#ifdef VAO_RAYS
float aoTransmittance(vec3 p, vec3 w, float u) {
    vec3 dir = w / uBoxSize;
    float h = uAoRadius / float(uAoSteps);
    float s0 = u * h;
    float entry = aoBoxEntry(p, dir);
    if (entry >= uAoRadius) return 1.0;
    // Samples s0 + k h before the radius: an integer count (uAoSteps at
    // most), from the first at or after the box entry.
    int count = boundedSampleCount(uAoRadius - s0, h, uAoSteps);
    int k = raySampleIndexAt(entry, s0, h, count);
    float sRecheck = -1.0;
    float depth = 0.0;  // sum of -ln(1 - a) over the samples
    float attenuatedOcclusion = 0.0;  // sum of tau(s) T(s) a(s), for uAoAttenuated
    bool skip = uAoSkip != 0 && uSkipEmpty != 0;
    while (k < count) {
        float s = s0 + float(k) * h;
        vec3 q = p + s * dir;
        if (!aoInsideBox(q)) break;  // the box is convex: the ray does not come back
        if (skip && s >= sRecheck) {
            ivec3 brick = clamp(ivec3(q * uBrickScale), ivec3(0), uBrickGrid - 1);
            int dist = int(texelFetch(uOccupancy, brick, 0).r) - uAoSkipMargin;
            AO_COUNT_LOOKUP();
            float sExit = s + aoBrickCubeExit(q, dir, max(dist, 1));
            if (dist > 0) {
                // Stay on the sample lattice s0 + k h: skipping drops only
                // samples of zero opacity.
                k = max(k + 1, raySampleIndexAt(sExit, s0, h, count));
                continue;
            }
            sRecheck = sExit;
        }
        if (aoInsideMedium(q)) {
            float a = texture(uAoOpacity, q * uAoTexScale).r;
            AO_COUNT_FETCH();
            float before = depth;
            depth -= log(max(1.0 - a, 1e-6));
            if (uAoAttenuated != 0)  // T before the sample minus T after it, times tau(s)
                attenuatedOcclusion +=
                    (exp(-before * h / uAoRefStep) - exp(-depth * h / uAoRefStep)) *
                    max(1.0 - s / uAoRadius, 0.0);
            if (depth * h > 24.0 * uAoRefStep) break;  // T < 4e-11
        }
        ++k;
    }
    return uAoAttenuated != 0 ? 1.0 - attenuatedOcclusion : exp(-depth * h / uAoRefStep);
}
#endif

#ifdef VCT_CONES
float aoTransmittance(vec3 p, vec3 w, float u) {
    vec3 dir = w / uBoxSize;
    float s = aoBoxEntry(p, dir);
    float occlusion = 0.0;
    float attenuatedOcclusion = 0.0;  // sum of tau(s) T(s) a(s), for uAoAttenuated
    // Steps grow with the cone, and are at least half a reference step
    // (but the last): uAoMaxConeSteps (CPU, from the radius) bounds them.
    for (int k = 0; k < uAoMaxConeSteps && s < uAoRadius && occlusion < 0.999; ++k) {
        float diameter = max(2.0 * s * uAoTanHalf, uAoTexel);
        // The level whose texel is the cone's radius: a trilinear fetch
        // there spans about the cone's diameter.
        float level = clamp(log2(0.5 * diameter / uAoTexel), 0.0, uAoMaxLevel);
        float stepLength = min(max(uAoConeStep * diameter, 0.5 * uAoRefStep), uAoRadius - s);
        if (stepLength < 1e-4 * uAoRefStep) break;  // the last step rounded away
        vec3 q = p + (s + 0.5 * stepLength) * dir;
        if (!aoInsideBox(q)) break;
        if (aoInsideMedium(q)) {
            float a = textureLod(uAoOpacity, q * uAoTexScale, level).r;
            AO_COUNT_FETCH();
            float corrected = 1.0 - pow(max(1.0 - a, 0.0), stepLength / uAoRefStep);
            float tau = max(1.0 - (s + 0.5 * stepLength) / uAoRadius, 0.0);
            attenuatedOcclusion += (1.0 - occlusion) * corrected * tau;
            occlusion += (1.0 - occlusion) * corrected;
        }
        s += stepLength;
    }
    return 1.0 - (uAoAttenuated != 0 ? attenuatedOcclusion : occlusion);
}
#endif

float aoVisibility(vec3 p, float t) {
    vec3 n = vec3(0.0, 0.0, 1.0);
    float offset = uAoOffset;
    bool hemisphere = true;
#ifdef MESH_DEPTH
    // At a mesh surface: its normal, and an origin outside the voxels the
    // mesh itself was voxelised into (docs/meshes.md).
    if (meshIsFirstHit(t)) {
        n = gMeshNormal;
        offset = max(uAoOffset, uAoMeshOffset);
    } else
#endif
        hemisphere = aoNormal(p, n);
    uvec2 pixel = uvec2(gl_FragCoord.xy);
#ifdef VAO_RAYS
    vec2 shift = vec2(jitter01(pixel, uFrameIndex), jitter01(pixel, uFrameIndex + 7919u));
    float u = jitter01(pixel, uFrameIndex + 104729u);
#else
    vec2 shift = vec2(0.0);  // a fixed cone set: few cones, no noise
    float u = 0.5;
#endif
    float sum = 0.0;
    float weights = 0.0;
    // Rays and cones start offset along the normal, out of the own voxel:
    // interpolated pre-classified opacity reaches half a voxel out of a
    // surface, and a cone's footprint is wider still.
    vec3 origin = hemisphere ? p + offset * n / uBoxSize : p;
    for (int j = 0; j < uAoDirections; ++j) {
        vec3 w = aoDirection(j, shift, hemisphere, n);
        float weight = uAoCosine != 0 && hemisphere ? max(dot(w, n), 0.0) : 1.0;
        sum += weight * aoTransmittance(origin, w, u);
        weights += weight;
    }
    return weights > 0.0 ? sum / weights : 1.0;
}

void vaoWrite(bool hit, vec3 p, float t, float alpha) {
    float visibility = hit ? aoVisibility(p, t) : 1.0;
#ifdef VAO_COUNT_SAMPLES
    if (hit) {
        atomicAdd(gAoFetches, gPixelFetches);
        atomicAdd(gAoLookups, gPixelLookups);
        atomicAdd(gAoHits, 1u);
    }
#endif
    imageStore(uAoOut, ivec2(gl_FragCoord.xy),
               vec4(visibility, hit ? t : -1.0, alpha, hit ? 1.0 : 0.0));
}
#endif
