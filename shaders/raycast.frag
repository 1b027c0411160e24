#version 450 core
// Front-to-back ray casting (docs/methods/baselines.md): emission-absorption, or
// Blinn-Phong when SHADING_PHONG is defined. Opacity correction for the step
// is baked into the transfer-function table on the CPU.
#include "common_bindings.glsl"
#include "common_ray.glsl"
#include "common_shading.glsl"
#include "common_bspline.glsl"

#if defined(SHADING_PHONG) && !defined(GRADIENT_ON_THE_FLY)
// rgb = gradient + 0.5, a = stored scalar (see gradient_build.comp)
layout(binding = BINDING_GRADIENT) uniform sampler3D uVolume;
#else
layout(binding = BINDING_VOLUME) uniform sampler3D uVolume;
#endif
layout(binding = BINDING_TRANSFER_FUNCTION) uniform sampler1D uTransferFunction;
layout(binding = BINDING_OCCUPANCY) uniform usampler3D uOccupancy;

uniform float uStep;           // world mm between samples
uniform int uJitter;  // 0 none, 1 per-pixel hash, 2 interleaved 2x2 (rayStartOffset)
uniform uint uFrameIndex;
uniform float uPassOffset;     // pass k of n: k/n, added to the jitter (stratified passes)
uniform int uSkipEmpty;
uniform vec3 uBrickScale;      // texture space -> brick space (dims / brick size)
uniform ivec3 uBrickGrid;
uniform float uTermination;    // early ray termination opacity (1.0 disables)
uniform float uValueScale;     // stored value -> f
uniform float uValueBias;
uniform float uTfSize;         // entries in the TF table
uniform vec4 uBackground;

out vec4 fragColor;

vec4 transfer(float f) {
    float u = (clamp(f, 0.0, 1.0) * (uTfSize - 1.0) + 0.5) / uTfSize;
    return texture(uTransferFunction, u);
}

// volumeGradient/volumeScalar of lit frames: stored or on the fly.
#include "volume_gradient.glsl"
// First-hit hooks of dsat3d and vom: empty unless SHADING_DSAT3D / VOM_DEPTH.
#include "dsat3d_occlusion.glsl"
#include "vom_depth.glsl"
// Per-sample hook of lightvol: empty unless SHADING_LIGHTVOL.
#include "lightvol_shade.glsl"
// Scene meshes (depth limit and composite): empty unless MESH_DEPTH.
#include "mesh_composite.glsl"
#include "vao_ao.glsl"
// Per-sample (DVR) or first-hit (isosurface) hook of lhist: empty unless SHADING_LHIST.
#include "lhist_shade.glsl"
// sampleVolume/brickedTexel of a bricked volume: empty unless VOLUME_BRICKED.
#include "bricked_volume.glsl"
#if defined(SHADING_DSAT3D) || defined(VOM_DEPTH) || defined(VAO_FIRST_HIT) || \
    defined(LHIST_ISOSURFACE)
#define RAYCAST_FIRST_HIT 1
uniform float uFirstHitThreshold;  // accumulated opacity that marks the first hit
#endif

// Loop counters for tests (RAYCAST_COUNT_SAMPLES): iterations of the march
// (samples and leaps) summed over the image and the most of any one ray.
#ifdef RAYCAST_COUNT_SAMPLES
layout(std430, binding = SSBO_RAY_COUNTERS) buffer RayCounters {
    uint gRayIterations;
    uint gRayIterationsMax;
};
uint gPixelIterations = 0u;
void rayCountWrite() {
    atomicAdd(gRayIterations, gPixelIterations);
    atomicMax(gRayIterationsMax, gPixelIterations);
}
#define RAYCAST_COUNT_ITERATION() (++gPixelIterations)
#define RAYCAST_COUNT_WRITE() rayCountWrite()
#else
#define RAYCAST_COUNT_ITERATION()
#define RAYCAST_COUNT_WRITE()
#endif

// Where in its first step the ray takes its first sample, in [0,1) steps.
// 1: a per-pixel hash, so the fixed lattice does not freeze into wood grain
// (final frames average stratified passes of it). 2, interactive frames:
// interleaved sampling (Keller and Heidrich, EGWR 2001). The four pixels of
// each 2x2 block start a quarter step apart (a Bayer order), the block's
// pattern shifted by one hash per frame; the server's 3x3 tent gives each
// phase a quarter of the weight, so the frame is the mean of four strata,
// not one white-noise sample, and far fewer bytes to encode.
float rayStartOffset(uvec2 pixel) {
    if (uJitter == 0) return 0.5;
    if (uJitter == 1) return jitter01(pixel, uFrameIndex);
    const uint phase = ((pixel.x & 1u) << 1u) | ((pixel.x ^ pixel.y) & 1u);
    return float(phase) * 0.25 + jitter01(uvec2(0u), uFrameIndex);
}

// World t where the ray leaves the cube of bricks around p with Chebyshev
// radius radius-1 (radius 1: p's own brick). An occupancy value d > 0 says
// every brick within radius d-1 is empty.
float exitBrickCube(Ray ray, vec3 p, uint radius) {
    vec3 brick = clamp(floor(p * uBrickScale), vec3(0.0), vec3(uBrickGrid - 1));
    vec3 lo = brick - float(radius - 1u);
    vec3 hi = brick + float(radius);
    vec3 db = ray.direction * uBrickScale;
    vec3 ob = ray.origin * uBrickScale;
    vec3 exitPlane = mix(lo, hi, step(0.0, db));
    // Axes the ray runs parallel to never bound the exit; selecting them out
    // also avoids -inf from a direction component of -0.
    vec3 tAxis = mix((exitPlane - ob) / db, vec3(1e30), lessThan(abs(db), vec3(1e-20)));
    return min(min(tAxis.x, tAxis.y), tAxis.z);
}

void main() {
    Ray ray = makeRay(gl_FragCoord.xy);
    vec4 acc = vec4(0.0);
#ifdef RAYCAST_FIRST_HIT
    bool firstHit = false;
    vec3 firstHitP = vec3(0.0);
    float firstHitT = 0.0;
#endif
#ifdef MESH_DEPTH
    meshLoad();
#endif
    if (ray.tFar > ray.tNear) {
        float offset = fract(rayStartOffset(uvec2(gl_FragCoord.xy)) + uPassOffset);
        float t0 = ray.tNear + offset * uStep;
        int count = raySampleCount(t0, ray.tFar, uStep);
        vec3 viewDir = -ray.worldDir;
        // One flat loop whose iterations are either a leap over empty
        // bricks or a sample, so neighbouring rays stay in step (SIMD
        // rasterisers run 8 lanes together). The occupancy grid is read only
        // when the ray enters a new brick (t passes tRecheck).
        float tRecheck = -1.0;
        int i = 0;
        while (i < count) {
            float t = t0 + float(i) * uStep;
            RAYCAST_COUNT_ITERATION();
#ifdef MESH_DEPTH
            if (meshReached(t, viewDir, acc)) {
#ifdef RAYCAST_FIRST_HIT
                if (!firstHit && acc.a >= uFirstHitThreshold) {
                    firstHit = true;
                    firstHitP = ray.origin + gMeshT * ray.direction;
                    firstHitT = gMeshT;
                }
#endif
                if (acc.a >= uTermination) break;
            }
#endif
#ifdef VOLUME_BRICKED
            if (t >= tRecheck) {  // also where a bricked ray finds its brick
#else
            if (uSkipEmpty != 0 && t >= tRecheck) {
#endif
                vec3 p = ray.origin + t * ray.direction;
#ifdef VOLUME_BRICKED
                float tExit;
                uint dist = brickedEmptyExit(ray, p, tExit) ? 1u : 0u;
#else
                ivec3 brick = clamp(ivec3(p * uBrickScale), ivec3(0), uBrickGrid - 1);
                uint dist = texelFetch(uOccupancy, brick, 0).r;
                float tExit = exitBrickCube(ray, p, max(dist, 1u));
#endif
                if (dist > 0u) {
                    // Stay on the sample lattice t0 + k*step so skipping
                    // changes no sample that contributes.
                    i = max(i + 1, raySampleIndexAt(tExit, t0, uStep, count));
                    continue;
                }
                tRecheck = tExit;
            }
            vec3 p = ray.origin + t * ray.direction;
#ifdef VOLUME_BRICKED
            vec4 s = brickedTexel(p);
#elif defined(GRADIENT_ON_THE_FLY)
            vec4 s = vec4(0.5, 0.5, 0.5, textureVolume(uVolume, p).r);
#else
            vec4 s = textureVolume(uVolume, p);  // scalar, or gradient and scalar
#endif
#ifdef SHADING_PHONG
            float f = s.a * uValueScale + uValueBias;
#else
            float f = s.r * uValueScale + uValueBias;
#endif
            vec4 c = transfer(f);
            // A gradient taken on the fly costs six taps: only the samples
            // the transfer function shows pay them.
#ifdef GRADIENT_ON_THE_FLY
            if (c.a > 0.0) s.rgb = gradientOnTheFly(p) + 0.5;
#elif defined(VOLUME_BRICKED) && defined(SHADING_PHONG)
            if (c.a > 0.0) s.rgb = brickedGradient(p) + 0.5;
#endif
#if defined(SHADING_LIGHTVOL) && defined(SHADING_PHONG)
            c.rgb = lightvolShade(c.rgb, s.rgb - 0.5, p, viewDir);
#elif defined(SHADING_LIGHTVOL)
            c.rgb = lightvolShadeDiffuse(c.rgb, p);
#elif defined(SHADING_LHIST)
            c = lhistSample(c, s.rgb - 0.5, p, viewDir);
#elif defined(SHADING_PHONG)
            c.rgb = shadePhong(c.rgb, s.rgb - 0.5, viewDir);
#endif
            acc.rgb += (1.0 - acc.a) * c.a * c.rgb;
            acc.a += (1.0 - acc.a) * c.a;
#ifdef RAYCAST_FIRST_HIT
            if (!firstHit && acc.a >= uFirstHitThreshold) {
                firstHit = true;
                firstHitP = p;
                firstHitT = t;
            }
#endif
            if (acc.a >= uTermination) break;
            ++i;
        }
    }
    RAYCAST_COUNT_WRITE();
#ifdef MESH_DEPTH
    // A mesh beyond the volume's end on this ray (or on a ray missing it).
    if (meshReached(1e30, -ray.worldDir, acc)) {
#ifdef RAYCAST_FIRST_HIT
        if (!firstHit && acc.a >= uFirstHitThreshold) {
            firstHit = true;
            firstHitP = ray.origin + gMeshT * ray.direction;
            firstHitT = gMeshT;
        }
#endif
    }
#endif
#ifdef SHADING_DSAT3D
    if (firstHit) acc.rgb = dsat3dShade(acc.rgb, firstHitP);
#endif
#ifdef VOM_DEPTH
    vomWriteDepth(firstHit, firstHitP, firstHitT);
#endif
#ifdef LHIST_ISOSURFACE
    if (firstHit) acc.rgb = lhistShadeHit(acc.rgb, acc.a, firstHitP, -ray.worldDir);
#endif
#ifdef VAO_FIRST_HIT
    vaoWrite(firstHit, firstHitP, firstHitT, acc.a);
#endif
    fragColor = vec4(acc.rgb + (1.0 - acc.a) * uBackground.rgb,
                     1.0 - (1.0 - acc.a) * (1.0 - uBackground.a));
}
