// Shared by the progressive reference renderers (docs/methods/evaluation.md;
// docs/RENDERING.md "Reference renderers"). Include after common_ray.glsl.
//
// Optical model (docs/methods/baselines.md): tau_a(f) is the opacity of one reference
// step dt0 (one voxel of the smallest spacing, mm), so the extinction is
// sigma(f) = -ln(1 - tau_a(f)) / dt0 per mm. Primary rays composite with the
// step-corrected TF table exactly as raycast.frag does; secondary rays (AO,
// shadow) integrate sigma from the extinction table, whose entries are
// sigma * dt0 (dimensionless).
//
// A batch is one independent estimate per pixel built from K samples
// (uSamplesPerBatch); batches are averaged with Welford's update, so the
// spread between batches gives an honest standard error of the pixel mean.

#include "common_bspline.glsl"

layout(binding = BINDING_VOLUME) uniform sampler3D uVolume;
layout(binding = BINDING_TRANSFER_FUNCTION) uniform sampler1D uTransferFunction;
layout(binding = BINDING_OCCUPANCY) uniform usampler3D uOccupancy;
layout(binding = BINDING_EXTINCTION) uniform sampler1D uExtinction;
layout(binding = IMAGE_ACCUM_MEAN, rgba32f) uniform image2D uMean;
layout(binding = IMAGE_ACCUM_M2, rgba32f) uniform image2D uM2;

uniform float uStep;          // primary step, world mm
uniform int uSkipEmpty;
uniform vec3 uBrickScale;     // texture space -> brick space
uniform ivec3 uBrickGrid;
uniform float uTermination;   // early ray termination opacity (> 1 disables)
uniform float uValueScale;    // stored value -> f
uniform float uValueBias;
uniform float uTfSize;        // entries of the TF and extinction tables
uniform vec4 uBackground;
uniform float uRefStep;       // dt0 = smallest spacing, mm
uniform uint uBatch;          // batches accumulated before this one
uniform uint uSeed;           // random stream of the method
uniform int uAccumulate;      // 0: converged, only display the mean
uniform int uSamplesPerBatch; // K
uniform vec2 uBandRows;       // rows [begin, end) this frame adds a batch to
uniform vec2 uBandColumns;    // and their columns [begin, end)
uniform int uMaxSecondarySamples;  // cap on an AO or shadow ray's steps (MAX_RAY_SAMPLES)

// Whether this fragment adds a sample this frame; the others show the mean.
bool accumulating(ivec2 pixel) {
    return uAccumulate != 0 && float(pixel.y) >= uBandRows.x && float(pixel.y) < uBandRows.y &&
           float(pixel.x) >= uBandColumns.x && float(pixel.x) < uBandColumns.y;
}

// --- Random numbers: a Weyl sequence through the PCG hash, seeded per
// pixel, batch and method, so every image is reproducible.
uint rngSeed(uvec2 pixel, uint batch, uint stream) {
    return pcgHash(pixel.x + pcgHash(pixel.y + pcgHash(batch + pcgHash(stream))));
}

float rand01(inout uint state) {
    state += 0x9E3779B9u;
    return float(pcgHash(state) >> 8) * (1.0 / 16777216.0);  // [0, 1)
}

// --- The TF-applied volume.
// Reconstructed as the method's `reconstruction` parameter selects
// (common_bspline.glsl), on primary and secondary rays alike.
float scalarAt(vec3 p) { return textureVolume(uVolume, p).r * uValueScale + uValueBias; }

float tableCoord(float f) { return (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize; }

vec4 transfer(float f) { return texture(uTransferFunction, tableCoord(f)); }

// sigma(f) * dt0.
float opticalDepthPerReferenceStep(float f) { return texture(uExtinction, tableCoord(f)).r; }

// The medium is the clip box (inside [0,1]^3, validated) minus the clipped
// half-space: what the primary rays see is also what occludes.
bool insideMedium(vec3 p) {
    if (any(lessThan(p, uClipMin)) || any(greaterThan(p, uClipMax))) return false;
    return dot(uClipPlane.xyz, uClipPlane.xyz) == 0.0 ||
           dot(uClipPlane.xyz, p) + uClipPlane.w >= 0.0;
}

// World distance from p along dirTex (texture space per mm) to the exit of
// the clip box.
// The exit of each slab is the larger of its two plane distances; this also
// holds for a zero component of either sign (+inf), where choosing the
// plane by the sign of the direction would give -inf for -0.
float exitDistance(vec3 p, vec3 dirTex) {
    vec3 t = max((uClipMin - p) / dirTex, (uClipMax - p) / dirTex);
    return max(min(min(t.x, t.y), t.z), 0.0);
}

// T = exp(-integral_0^L sigma(p + s w) ds) (Beer-Lambert). Stochastic
// midpoint quadrature: M = ceil(L / ds) equal steps h = L / M, samples at
// s_j = (j + u) h with one uniform u, so the optical depth is unbiased and
// the segment [0, L] is covered exactly.
float transmittance(vec3 p, vec3 dirTex, float lengthWorld, float stepWorld, float u) {
    if (!(lengthWorld > 0.0)) return 1.0;
    int steps = max(boundedSampleCount(lengthWorld, stepWorld, uMaxSecondarySamples), 1);
    float h = lengthWorld / float(steps);
    float scale = h / uRefStep;
    float depth = 0.0;
    for (int j = 0; j < steps; ++j) {
        vec3 q = p + ((float(j) + u) * h) * dirTex;
        if (insideMedium(q)) depth += opticalDepthPerReferenceStep(scalarAt(q));
        if (depth * scale > 24.0) break;  // T < 4e-11
    }
    return exp(-depth * scale);
}

// World t where the ray leaves the cube of empty bricks around p, as in
// raycast.frag (skipping changes no contributing sample), with the exit
// taken as in exitDistance so a -0 direction component cannot give -inf.
float exitBrickCube(Ray ray, vec3 p, uint radius) {
    vec3 brick = clamp(floor(p * uBrickScale), vec3(0.0), vec3(uBrickGrid - 1));
    vec3 lo = brick - float(radius - 1u);
    vec3 hi = brick + float(radius);
    vec3 db = ray.direction * uBrickScale;
    vec3 ob = ray.origin * uBrickScale;
    vec3 tAxis = max((lo - ob) / db, (hi - ob) / db);
    return min(min(tAxis.x, tAxis.y), tAxis.z);
}

// Defined by the including shader: the accumulated opacity crossed target
// level j at sample p (texture space) whose TF colour is rgb. Returns true to
// end the march.
bool onTarget(int j, vec3 p, vec3 rgb, inout uint rng);

// Texture-space point of the last primary sample with zero TF opacity
// before the current one (or of the last leapt empty brick): the point just
// outside the medium the march is in when onTarget is called.
vec3 gMediumEntry = vec3(0.0);

struct Composite {
    vec3 rgb;     // premultiplied C = sum_i (1 - A_i) a_i c_i
    float alpha;  // A
};

// Front-to-back emission-absorption along the primary ray (docs/methods/baselines.md),
// jittered per batch, which also picks sample points by opacity level:
// target j is the sample i with A_i <= level_j < A_i + (1 - A_i) a_i.
// Stratified levels level_j = (j + xi_j) / K select sample i for each j
// with probability summing to K w_i, w_i = (1 - A_i) a_i its compositing
// weight, so (1/K) sum_j g(x_j) estimates sum_i w_i g(x_i) without bias
// (levels above the termination opacity select nothing, as the composite
// stops there too). A fixed level (K = 1) gives the first sample where A
// reaches it: the first-hit shaded point.
Composite marchPrimary(Ray ray, int targets, bool stratified, float fixedLevel,
                       inout uint rng) {
    Composite acc = Composite(vec3(0.0), 0.0);
    if (!(ray.tFar > ray.tNear)) return acc;
    float t0 = ray.tNear + rand01(rng) * uStep;
    int count = raySampleCount(t0, ray.tFar, uStep);
    int i = 0;
    int j = 0;
    float level = stratified ? rand01(rng) / float(targets) : fixedLevel;
    float tRecheck = -1.0;
    bool stop = false;
    gMediumEntry = ray.origin + (t0 - uStep) * ray.direction;
    while (i < count) {
        float t = t0 + float(i) * uStep;
        if (uSkipEmpty != 0 && t >= tRecheck) {
            vec3 p = ray.origin + t * ray.direction;
            ivec3 brick = clamp(ivec3(p * uBrickScale), ivec3(0), uBrickGrid - 1);
            uint dist = texelFetch(uOccupancy, brick, 0).r;
            float tExit = exitBrickCube(ray, p, max(dist, 1u));
            if (dist > 0u) {
                i = max(i + 1, raySampleIndexAt(tExit, t0, uStep, count));
                // still in the leap
                gMediumEntry = ray.origin + (t0 + float(i - 1) * uStep) * ray.direction;
                continue;
            }
            tRecheck = tExit;
        }
        vec3 p = ray.origin + t * ray.direction;
        vec4 c = transfer(scalarAt(p));
        if (c.a == 0.0) gMediumEntry = p;
        float after = acc.alpha + (1.0 - acc.alpha) * c.a;
        while (j < targets && c.a > 0.0 && after >= level) {
            if (onTarget(j, p, c.rgb, rng)) stop = true;
            ++j;
            level = stratified ? (float(j) + rand01(rng)) / float(targets) : 2.0;
        }
        acc.rgb += (1.0 - acc.alpha) * c.a * c.rgb;
        acc.alpha = after;
        if (stop || acc.alpha >= uTermination) break;
        ++i;
    }
    return acc;
}

// Adds this batch's estimate x to the pixel's running mean and sum of
// squared deviations (Welford: no cancellation in fp32 however many batches)
// and returns the mean to display. Each fragment owns its pixel, so the
// read-modify-write needs no atomics.
vec4 accumulate(ivec2 pixel, vec4 x) {
    // The first batch starts the images (never cleared: on llvmpipe clearing
    // two RGBA32F images of 2048² took a third of a second per new camera);
    // the same values as the update below from zero.
    if (uBatch == 0u) {
        imageStore(uMean, pixel, x);
        imageStore(uM2, pixel, vec4(0.0));
        return x;
    }
    vec4 mean = imageLoad(uMean, pixel);
    vec4 delta = x - mean;
    mean += delta / float(uBatch + 1u);
    vec4 m2 = imageLoad(uM2, pixel) + delta * (x - mean);
    imageStore(uMean, pixel, mean);
    imageStore(uM2, pixel, m2);
    return mean;
}
