// Sampling a bricked multi-resolution volume (docs/large-volumes.md,
// "Rendering bricked volumes"): the page table of the frame's level names
// the atlas slot of the brick around p; a brick that is not resident falls
// back to the next coarser level that has it (the coarsest level is always
// resident). Each brick stores one voxel of its neighbours (the apron), so
// trilinear filtering inside its slot equals trilinear filtering of the
// whole level and bricks meet without seams. Bricks the frame wanted but
// did not find, and resident bricks it used, are recorded as bits for the
// CPU (ray-guided paging). Empty unless VOLUME_BRICKED.
#ifdef VOLUME_BRICKED
#include "bricked_page.glsl"

layout(binding = BINDING_BRICK_ATLAS) uniform sampler3D uBrickAtlas;
layout(binding = BINDING_BRICK_PAGES) uniform usampler3D uBrickPages;
// Words [0, uFeedbackWords): bricks wanted but missing; then as many for
// resident bricks used. Bit i is brick i of the pyramid's index.
layout(std430, binding = SSBO_BRICK_FEEDBACK) buffer BrickFeedback { uint gBrickBits[]; };

uniform int uBrickLevel;   // the frame's level
uniform int uBrickLevels;  // levels in the pyramid
// Level-0 voxels / 2^level per axis: level voxel i averages level-0 voxels
// [2^level i, 2^level (i + 1)), so a level of odd-sized parents reaches
// past the volume's end and p maps by this scale, not by its own size.
uniform vec3 uLevelScale[BRICK_MAX_LEVELS];
uniform ivec3 uLevelBricks[BRICK_MAX_LEVELS];
uniform int uLevelPageZ[BRICK_MAX_LEVELS];      // the level's first slice in uBrickPages
uniform uint uLevelFirstBrick[BRICK_MAX_LEVELS];
uniform int uBrickInterior;                     // voxels per brick edge without the apron
uniform int uBrickApron;
uniform float uSlotSize;                        // voxels per slot edge (brick size)
uniform vec3 uInvAtlasSize;                     // 1 / atlas texels per axis
uniform uint uFeedbackWords;

// A ray marks each brick once while it stays in it (neighbouring samples
// share bricks), which keeps the atomics to about one per brick per ray.
uint gLastMarked = 0xFFFFFFFFu;
void brickMark(uint brick, bool missing) {
    if (brick == gLastMarked) return;
    gLastMarked = brick;
    uint word = (brick >> 5u) + (missing ? 0u : uFeedbackWords);
    uint bit = 1u << (brick & 31u);
    // Neighbouring rays have mostly set the bit already: a read spares the
    // atomic, which SIMD rasterisers run lane by lane.
    if (word < 2u * uFeedbackWords && (gBrickBits[word] & bit) == 0u)
        atomicOr(gBrickBits[word], bit);
}

// Level voxel position of p (texel units, centres at i + 0.5) and its brick.
vec3 brickLevelPosition(vec3 p, int level) {
    return clamp(p, vec3(0.0), vec3(1.0)) * uLevelScale[level];
}
ivec3 brickAt(vec3 x, int level) {
    return clamp(ivec3(floor(x / float(uBrickInterior))), ivec3(0), uLevelBricks[level] - 1);
}
uint brickPage(ivec3 b, int level) {
    return texelFetch(uBrickPages, ivec3(b.xy, b.z + uLevelPageZ[level]), 0).r;
}
uint brickIndex(ivec3 b, int level) {
    ivec3 n = uLevelBricks[level];
    return uLevelFirstBrick[level] + uint((b.z * n.y + b.y) * n.x + b.x);
}

// Where the samples of the frame-level brick gCachedBrick come from. The
// march looks its brick up where it tests for empty space (at every cell
// it enters, brickedEmptyExit), and the samples up to the next test lie in
// that cell, so in that brick (a sample rounded past the cell's face still
// lies in the brick's apron): a sample costs one texture fetch and no
// branch. Rasterisers that run 8 or 16 lanes together execute every branch
// any lane takes, so what a sample runs is what counts, not how often a
// lane needs it. A texel is texture(atlas, gOffset + p * gScale), or
// gValue where gConstant; gPage is the brick's page-table entry.
ivec3 gCachedBrick = ivec3(-1);
vec3 gOffset = vec3(0.0);
vec3 gScale = vec3(0.0);
float gValue = 0.0;
bool gConstant = false;
uint gPage = 0u;

// The frame-level brick b0 around p: its page entry names the slot and
// level its samples come from (its own, or a coarser ancestor's while it is
// missing: an even interior halves exactly, so bricks nest), or a constant.
// One report per brick a ray enters: missing, or used.
void brickLookup(vec3 p, ivec3 b0) {
    gCachedBrick = b0;
    uint page = brickPage(b0, uBrickLevel);
    gPage = page;
    int level = int((page >> uint(BRICK_PAGE_LEVEL_SHIFT)) & BRICK_PAGE_LEVEL_MASK);
    gConstant = (page & BRICK_PAGE_RESIDENT) == 0u;
    gValue = (page & BRICK_PAGE_CONSTANT) != 0u ? float(page & BRICK_PAGE_VALUE_MASK) / 65535.0 : 0.0;
    // The ancestor's brick, as the CPU nests them (b / 2 a level up).
    ivec3 b = b0 >> max(level - uBrickLevel, 0);
    uvec3 shift = uvec3(0u, 1u, 2u) * uint(BRICK_PAGE_SLOT_BITS);
    ivec3 s = ivec3((uvec3(page) >> shift) & BRICK_PAGE_SLOT_AXIS_MASK);
    // Level position relative to the brick's first stored voxel lies in
    // [apron, apron + interior]: the filter never leaves the slot.
    gOffset = (vec3(s) * uSlotSize - vec3(b * uBrickInterior - uBrickApron)) * uInvAtlasSize;
    // uLevelScale[level] without a per-lane gather: level 0's / 2^level.
    gScale = ldexp(uLevelScale[0], ivec3(-level)) * uInvAtlasSize;
    if ((page & (BRICK_PAGE_RESIDENT | BRICK_PAGE_FALLBACK)) != 0u)
        brickMark(brickIndex(b0, uBrickLevel), (page & BRICK_PAGE_FALLBACK) != 0u);
}

// The stored texel value at p (texture coordinates of the whole volume).
uniform vec3 uFrameBrickScale;  // frame level's bricks per unit of p (levelScale / interior)
uniform ivec3 uFrameLastBrick;  // its brick grid - 1
ivec3 frameBrickAt(vec3 q) {
    // q >= 0, so the int conversion is the floor.
    return min(ivec3(q * uFrameBrickScale), uFrameLastBrick);
}
// Anywhere: looks the brick up when p left the last one (phong's gradient
// taps reach into neighbouring bricks).
float sampleVolume(vec3 p) {
    vec3 q = clamp(p, vec3(0.0), vec3(1.0));
    ivec3 b = frameBrickAt(q);
    if (any(notEqual(b, gCachedBrick))) brickLookup(q, b);
    float t = texture(uBrickAtlas, gOffset + q * gScale).r;
    return gConstant ? gValue : t;
}
// In the brick of the march's last empty-space test.
float sampleCurrentBrick(vec3 p) {
    float t = texture(uBrickAtlas, gOffset + clamp(p, vec3(0.0), vec3(1.0)) * gScale).r;
    return gConstant ? gValue : t;
}

// Empty cells of resident bricks (BrickCells): bit c of the
// BRICK_CELL_WORDS words of brick i is set when its cell c is empty under
// the TF; a brick that is not resident has none set.
layout(std430, binding = SSBO_BRICK_CELLS) readonly buffer BrickCells { uint gCellEmpty[]; };

// World t where the ray leaves the box [lo, lo + 1] of a grid of `scale`
// boxes per unit of p.
float brickedBoxExit(Ray ray, vec3 scale, vec3 lo) {
    vec3 d = ray.direction * scale;
    vec3 o = ray.origin * scale;
    vec3 exitPlane = lo + step(0.0, d);
    // Axes the ray runs parallel to never bound the exit.
    vec3 t = mix((exitPlane - o) / d, vec3(1e30), lessThan(abs(d), vec3(1e-20)));
    return min(min(t.x, t.y), t.z);
}

// The march's test at every cell it enters (raycast.frag; with or without
// empty-space skipping, since it also looks the cell's brick up): true
// when skipping is on and the ray may leap to tExit, the exit of the frame
// level's brick around p when that brick is empty under the TF, or of p's
// cell when the cell is empty (only resident bricks have empty cells);
// otherwise tExit is the cell's exit, where to test again.
bool brickedEmptyExit(Ray ray, vec3 p, out float tExit) {
    vec3 q = clamp(p, vec3(0.0), vec3(1.0));
    ivec3 b = frameBrickAt(q);
    if (any(notEqual(b, gCachedBrick))) brickLookup(q, b);
    bool brickEmpty = (gPage & BRICK_PAGE_EMPTY) != 0u;
    vec3 cellScale = uFrameBrickScale * float(BRICK_CELLS);
    ivec3 c = clamp(ivec3(q * cellScale) - b * BRICK_CELLS, ivec3(0), ivec3(BRICK_CELLS - 1));
    uint cell = uint((c.z * BRICK_CELLS + c.y) * BRICK_CELLS + c.x);
    uint word = brickIndex(b, uBrickLevel) * uint(BRICK_CELL_WORDS) + (cell >> 5u);
    bool cellEmpty = (gCellEmpty[word] & (1u << (cell & 31u))) != 0u;
    // One exit computed: the brick's when it is empty, else the cell's.
    tExit = brickedBoxExit(ray, brickEmpty ? uFrameBrickScale : cellScale,
                           brickEmpty ? vec3(b) : vec3(b * BRICK_CELLS + c));
    return uSkipEmpty != 0 && (brickEmpty || cellEmpty);
}

// What raycast.frag reads per sample: the scalar in .r and .a (for phong
// in the layout of gradient_build.comp, .rgb left at a zero gradient).
// Phong's gradient, the central difference of f per voxel of the frame's
// level (a bricked volume has no gradient volume), is brickedGradient: the
// march takes it only for the samples the TF makes visible.
#ifdef SHADING_PHONG
uniform vec3 uBrickVoxel;  // one voxel of the frame's level, texture coordinates
uniform float uGradientScale;  // 0.5 * valueScale
#ifdef BRICK_GRADIENT_IN_SLOT
// With an apron of two voxels (BRICK_GRADIENT_IN_SLOT) a tap one voxel from
// any p of the brick filters within p's slot: six plain fetches, no lookups
// and no branch (a SIMD rasteriser runs both sides of any branch one of its
// lanes takes). A constant brick is constant over its apron too, so its
// gradient is 0. As exact as a lookup per tap, at 3.3x the unbricked frame
// on llvmpipe against 5.4x (docs/large-volumes.md).
// p's brick is the cached one: the march calls it right after
// brickedTexel(p), whose sample looked that brick up.
vec3 brickedGradient(vec3 p) {
    vec3 a = gOffset + clamp(p, vec3(0.0), vec3(1.0)) * gScale;
    vec3 d = uBrickVoxel * gScale;
    vec3 g = vec3(texture(uBrickAtlas, a + vec3(d.x, 0.0, 0.0)).r -
                      texture(uBrickAtlas, a - vec3(d.x, 0.0, 0.0)).r,
                  texture(uBrickAtlas, a + vec3(0.0, d.y, 0.0)).r -
                      texture(uBrickAtlas, a - vec3(0.0, d.y, 0.0)).r,
                  texture(uBrickAtlas, a + vec3(0.0, 0.0, d.z)).r -
                      texture(uBrickAtlas, a - vec3(0.0, 0.0, d.z)).r);
    return gConstant ? vec3(0.0) : g * uGradientScale;
}
#else
// A one-voxel apron: taps near a face reach past it, so each looks its own
// brick up.
vec3 brickedGradient(vec3 p) {
    vec3 h = uBrickVoxel;
    vec3 g = vec3(sampleVolume(p + vec3(h.x, 0.0, 0.0)) - sampleVolume(p - vec3(h.x, 0.0, 0.0)),
                  sampleVolume(p + vec3(0.0, h.y, 0.0)) - sampleVolume(p - vec3(0.0, h.y, 0.0)),
                  sampleVolume(p + vec3(0.0, 0.0, h.z)) - sampleVolume(p - vec3(0.0, 0.0, h.z)));
    return g * uGradientScale;
}
#endif
vec4 brickedTexel(vec3 p) { return vec4(0.5, 0.5, 0.5, sampleVolume(p)); }
#else
vec4 brickedTexel(vec3 p) { return vec4(sampleCurrentBrick(p)); }
#endif
#endif
