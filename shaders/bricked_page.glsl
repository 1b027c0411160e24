// Page-table entries of a bricked volume (docs/large-volumes.md, "Rendering
// bricked volumes"): the single source of truth shared by C++ and GLSL
// (STYLE.md 11). C++ includes this file too, so keep it to #define lines.
// An entry is one uint, and says where every sample inside its brick comes
// from, so a ray reads one entry per brick and never walks the levels:
//   RESIDENT | level << 24 | x | y << 8 | z << 16: the atlas slot at slot
//     coordinates (x, y, z) holds the brick of `level` around the sample
//     (the brick's own level, or with FALLBACK a coarser one: bricks nest);
//     shifts, not a division of a slot index: integer division is slow on
//     SIMD rasterisers;
//   CONSTANT | value: every voxel samples as value / 65535 (texel units);
//   FALLBACK: the brick itself is wanted but not resident (the rays report
//     it missing); what follows is its nearest coarser ancestor's entry;
//   EMPTY: the brick itself is fully transparent under the current TF.
#define BRICK_PAGE_MISSING 0u
#define BRICK_PAGE_RESIDENT 0x80000000u
#define BRICK_PAGE_CONSTANT 0x40000000u
#define BRICK_PAGE_EMPTY 0x20000000u
#define BRICK_PAGE_FALLBACK 0x10000000u
#define BRICK_PAGE_LEVEL_SHIFT 24
#define BRICK_PAGE_LEVEL_MASK 0xFu
#define BRICK_PAGE_SLOT_MASK 0x00FFFFFFu
#define BRICK_PAGE_SLOT_BITS 8
#define BRICK_PAGE_SLOT_AXIS_MASK 0xFFu
#define BRICK_PAGE_VALUE_MASK 0x0000FFFFu
// Levels fit the entry's 4 bits (16 levels: 62 * 2^15 voxels an edge).
#define BRICK_MAX_LEVELS 16
// Empty-space cells inside a brick (BrickCells): the interior is cut into
// BRICK_CELLS^3 cells (62 / 8 = 7.75 voxels, near the unbricked renderer's
// 8^3 blocks), one bit each, BRICK_CELL_WORDS uints per brick.
#define BRICK_CELLS 8
#define BRICK_CELL_WORDS 16
