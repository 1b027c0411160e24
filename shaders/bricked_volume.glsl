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
    if (word < 2u * uFeedbackWords) atomicOr(gBrickBits[word], 1u << (brick & 31u));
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

// Where the samples of the frame-level brick gCachedBrick come from:
// consecutive samples of a ray mostly share a brick, so the page table is
// read about once per brick per ray, and every sample costs one texture
// fetch (branch-free after the lookup: rasterisers that run 8 or 16 lanes
// together execute both sides of a divergent branch). A texel is
// texture(atlas, gOffset + p * gScale), or gValue where gConstant.
ivec3 gCachedBrick = ivec3(-1);
vec3 gOffset = vec3(0.0);
vec3 gScale = vec3(0.0);
float gValue = 0.0;
bool gConstant = false;

// Frame-level bricks nest in the bricks of every coarser level (an even
// interior halves exactly), so the level that has brick b0 serves all of it.
void brickLookup(vec3 p, ivec3 b0) {
    gCachedBrick = b0;
    gConstant = true;
    gValue = 0.0;  // not reached: the coarsest level is resident
    for (int level = uBrickLevel; level < uBrickLevels; ++level) {
        ivec3 b = level == uBrickLevel ? b0 : brickAt(brickLevelPosition(p, level), level);
        uint page = brickPage(b, level);
        if ((page & BRICK_PAGE_CONSTANT) != 0u) {
            gValue = float(page & BRICK_PAGE_VALUE_MASK) / 65535.0;
            return;
        }
        if ((page & BRICK_PAGE_RESIDENT) != 0u) {
            brickMark(brickIndex(b, level), false);
            uvec3 shift = uvec3(0u, 1u, 2u) * uint(BRICK_PAGE_SLOT_BITS);
            ivec3 s = ivec3((uvec3(page) >> shift) & BRICK_PAGE_SLOT_AXIS_MASK);
            // Level position relative to the brick's first stored voxel lies
            // in [apron, apron + interior]: the filter never leaves the slot.
            gOffset = (vec3(s) * uSlotSize - vec3(b * uBrickInterior - uBrickApron)) * uInvAtlasSize;
            gScale = uLevelScale[level] * uInvAtlasSize;
            gConstant = false;
            return;
        }
        if (level == uBrickLevel) brickMark(brickIndex(b, level), true);
    }
}

// The stored texel value at p (texture coordinates of the whole volume).
uniform vec3 uFrameBrickScale;  // frame level's bricks per unit of p (levelScale / interior)
uniform ivec3 uFrameLastBrick;  // its brick grid - 1
float sampleVolume(vec3 p) {
    vec3 q = clamp(p, vec3(0.0), vec3(1.0));
    // q >= 0, so the int conversion is the floor.
    ivec3 b = min(ivec3(q * uFrameBrickScale), uFrameLastBrick);
    if (any(notEqual(b, gCachedBrick))) brickLookup(q, b);
    float t = texture(uBrickAtlas, gOffset + q * gScale).r;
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

// The march's empty-space test (raycast.frag): true when the ray may leap
// to tExit, the exit of the frame level's brick around p when it is empty
// under the TF, or of p's cell of a resident brick when that cell is
// empty; otherwise tExit is where to test again (the cell's or, for a
// brick that is not resident, the brick's exit).
bool brickedEmptyExit(Ray ray, vec3 p, out float tExit) {
    vec3 q = clamp(p, vec3(0.0), vec3(1.0));
    ivec3 b = min(ivec3(q * uFrameBrickScale), uFrameLastBrick);
    uint page = brickPage(b, uBrickLevel);
    if ((page & (BRICK_PAGE_EMPTY | BRICK_PAGE_RESIDENT)) != BRICK_PAGE_RESIDENT) {
        tExit = brickedBoxExit(ray, uFrameBrickScale, vec3(b));
        return (page & BRICK_PAGE_EMPTY) != 0u;
    }
    vec3 cellScale = uFrameBrickScale * float(BRICK_CELLS);
    ivec3 c = clamp(ivec3(q * cellScale) - b * BRICK_CELLS, ivec3(0), ivec3(BRICK_CELLS - 1));
    tExit = brickedBoxExit(ray, cellScale, vec3(b * BRICK_CELLS + c));
    uint cell = uint((c.z * BRICK_CELLS + c.y) * BRICK_CELLS + c.x);
    uint word = brickIndex(b, uBrickLevel) * uint(BRICK_CELL_WORDS) + (cell >> 5u);
    return (gCellEmpty[word] & (1u << (cell & 31u))) != 0u;
}

// What raycast.frag reads per sample: the scalar in .r and .a, and for
// phong the central-difference gradient of f per voxel of the frame's level
// + 0.5 in .rgb (the layout of gradient_build.comp, computed on the fly:
// a bricked volume has no gradient volume).
#ifdef SHADING_PHONG
uniform vec3 uBrickVoxel;  // one voxel of the frame's level, texture coordinates
uniform float uGradientScale;  // 0.5 * valueScale
vec4 brickedTexel(vec3 p) {
    vec3 h = uBrickVoxel;
    vec3 g = vec3(sampleVolume(p + vec3(h.x, 0.0, 0.0)) - sampleVolume(p - vec3(h.x, 0.0, 0.0)),
                  sampleVolume(p + vec3(0.0, h.y, 0.0)) - sampleVolume(p - vec3(0.0, h.y, 0.0)),
                  sampleVolume(p + vec3(0.0, 0.0, h.z)) - sampleVolume(p - vec3(0.0, 0.0, h.z)));
    return vec4(g * uGradientScale + 0.5, sampleVolume(p));
}
#else
vec4 brickedTexel(vec3 p) { return vec4(sampleVolume(p)); }
#endif
#endif
