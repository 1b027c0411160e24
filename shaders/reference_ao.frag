#version 450 core
// `reference-ao`: the ambient-obscurance integral the AO approximations of
// docs/methods/{vom,dsat3d,lhist,vao}.md estimate (docs/methods/evaluation.md, docs/RENDERING.md
// "Reference renderers"). For a shaded point x, with directions w uniform in
// solid angle over the sphere S^2 or the hemisphere H(n) about the outward
// gradient normal n = -grad f / |grad f|:
//   V(x) = 1/|Omega| integral_Omega exp(-integral_0^R sigma(x + s w) ds) dw,
//   obscurance O(x) = 1 - V(x),
// R in mm, sigma per mm (see reference_common.glsl). Per batch the K
// directions are a randomly shifted rank-1 (Fibonacci) lattice over the
// unit square, mapped area-preservingly onto Omega: stratified and
// unbiased.
// first-hit: x = first sample where A >= threshold; pixel = C V(x) + (1-A) bg.
//   origin "first-hit" (default): the rays start at x, so V counts the
//   medium around x, the layer the primary ray crossed included: the
//   volumetric obscurance dsat3d, vao and vct estimate.
//   origin "surface": the rays start at x_s, the last primary
//   sample with zero opacity before x (just outside the medium x lies in),
//   about the normal of the medium's boundary there (the gradient of its
//   opacity, clip faces included): V is the obscurance of the visible surface by the
//   medium within R, not by the layer of it the primary ray crossed to reach
//   A >= threshold. (From x itself a flat wall at threshold 0.5 has
//   V = E2(ln 2) ~ 0.28 whatever its density: the layer's self-occlusion.)
//   This is the obscurance of a depth-map surface that vom estimates.
// every-sample: pixel = sum_i w_i c_i V(x_i) + (1-A) bg, AO output
//   sum_i w_i V(x_i) / A (compositing-weighted mean visibility).
#include "common_bindings.glsl"
#include "common_ray.glsl"
#include "reference_common.glsl"

uniform float uRadius;      // R, mm
uniform float uAoStep;      // quadrature step of the AO rays, mm
uniform int uHemisphere;    // 1: H(n), 0: S^2
uniform int uEverySample;   // 1: every sample, 0: first hit
uniform float uThreshold;   // first-hit opacity threshold
uniform int uOutputAo;      // 1: write V as grey
uniform int uSurfaceOrigin; // 1: first-hit rays start at gMediumEntry
uniform vec3 uDims;         // voxels
uniform vec3 uSpacing;      // mm per voxel

out vec4 fragColor;

const float GOLDEN_FRACTION = 0.6180339887498949;
// |grad f| * dt0 below which there is no surface to orient a hemisphere:
// use the sphere there.
const float FLAT_GRADIENT = 1e-4;

vec2 gShift;               // lattice shift of this pixel and batch
float gVisibilitySum = 0.0;
vec3 gShadedSum = vec3(0.0);
bool gHit = false;

// Outward normal (dense -> less dense) from central differences of f one
// voxel apart, in mm^-1; false where f is flat.
bool surfaceNormal(vec3 p, out vec3 n) {
    vec3 e = 1.0 / uDims;
    vec3 g = vec3(scalarAt(p + vec3(e.x, 0, 0)) - scalarAt(p - vec3(e.x, 0, 0)),
                  scalarAt(p + vec3(0, e.y, 0)) - scalarAt(p - vec3(0, e.y, 0)),
                  scalarAt(p + vec3(0, 0, e.z)) - scalarAt(p - vec3(0, 0, e.z))) /
             (2.0 * uSpacing);
    float magnitude = length(g);
    n = -g / max(magnitude, 1e-20);
    return magnitude * uRefStep > FLAT_GRADIENT;
}

// Opacity of the TF-applied medium, 0 outside it (clip box and plane).
float mediumOpacity(vec3 p) { return insideMedium(p) ? transfer(scalarAt(p)).a : 0.0; }

// Outward normal of the visible surface for origin "surface": minus the
// gradient of the medium's opacity, one voxel apart, so that clip faces and
// the volume's faces, where f itself may be flat or point along the cut,
// face out of the cut; false where the opacity is flat.
bool mediumNormal(vec3 p, out vec3 n) {
    vec3 e = 1.0 / uDims;
    vec3 g = vec3(mediumOpacity(p + vec3(e.x, 0, 0)) - mediumOpacity(p - vec3(e.x, 0, 0)),
                  mediumOpacity(p + vec3(0, e.y, 0)) - mediumOpacity(p - vec3(0, e.y, 0)),
                  mediumOpacity(p + vec3(0, 0, e.z)) - mediumOpacity(p - vec3(0, 0, e.z))) /
             (2.0 * uSpacing);
    float magnitude = length(g);
    n = -g / max(magnitude, 1e-20);
    return magnitude * uRefStep > FLAT_GRADIENT;
}

// Lattice point j of K mapped to a unit direction (local world frame):
// uniform in solid angle, z = cos(theta) uniform on [-1,1] or [0,1].
vec3 latticeDirection(int j, bool hemisphere, vec3 n) {
    float k = float(uSamplesPerBatch);
    float u = fract((float(j) + 0.5) / k + gShift.x);
    float v = fract(float(j) * GOLDEN_FRACTION + gShift.y);
    float z = hemisphere ? u : 1.0 - 2.0 * u;
    float r = sqrt(max(1.0 - z * z, 0.0));
    float phi = 6.283185307179586 * v;
    vec3 local = vec3(r * cos(phi), r * sin(phi), z);
    if (!hemisphere) return local;
    // Orthonormal basis about n (Duff et al. 2017, branchless).
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 b1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 b2 = vec3(b, s + n.y * n.y * a, -n.y);
    return local.x * b1 + local.y * b2 + local.z * n;
}

// Transmittance from p over R along lattice direction j.
float visibilitySample(int j, vec3 p, bool hemisphere, vec3 n, inout uint rng) {
    vec3 w = latticeDirection(j, hemisphere, n);
    return transmittance(p, w / uBoxSize, uRadius, uAoStep, rand01(rng));
}

bool onTarget(int j, vec3 p, vec3 rgb, inout uint rng) {
    vec3 n = vec3(0.0, 0.0, 1.0);
    bool fromSurface = uSurfaceOrigin != 0 && uEverySample == 0;
    vec3 origin = fromSurface ? gMediumEntry : p;
    bool hemisphere =
        uHemisphere != 0 && (fromSurface ? mediumNormal(origin, n) : surfaceNormal(p, n));
    if (uEverySample != 0) {
        float visibility = visibilitySample(j, p, hemisphere, n, rng);
        gVisibilitySum += visibility;
        gShadedSum += rgb * visibility;
        return false;
    }
    for (int k = 0; k < uSamplesPerBatch; ++k)
        gVisibilitySum += visibilitySample(k, origin, hemisphere, n, rng);
    gHit = true;
    return uOutputAo != 0;  // the AO term needs nothing behind the hit
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    if (!accumulating(pixel)) discard;  // ReferencePass scissors to the band
    uint rng = rngSeed(uvec2(pixel), uBatch, uSeed);
    gShift = vec2(rand01(rng), rand01(rng));
    Ray ray = makeRay(gl_FragCoord.xy);
    bool every = uEverySample != 0;
    Composite c = marchPrimary(ray, every ? uSamplesPerBatch : 1, every, uThreshold, rng);
    float k = float(uSamplesPerBatch);
    vec3 background = (1.0 - c.alpha) * uBackground.rgb;
    float alpha = 1.0 - (1.0 - c.alpha) * (1.0 - uBackground.a);
    vec4 estimate;
    if (every) {
        // The ratio's denominator A is exact for this batch's primary ray.
        float visibility = c.alpha > 0.0 ? gVisibilitySum / (k * c.alpha) : 1.0;
        estimate = uOutputAo != 0 ? vec4(vec3(visibility), 1.0)
                                  : vec4(gShadedSum / k + background, alpha);
    } else {
        float visibility = gHit ? gVisibilitySum / k : 1.0;
        estimate = uOutputAo != 0 ? vec4(vec3(visibility), 1.0)
                                  : vec4(c.rgb * visibility + background, alpha);
    }
    fragColor = accumulate(pixel, estimate);
}
