// Page-table entries of a bricked volume (docs/large-volumes.md, "Rendering
// bricked volumes"): the single source of truth shared by C++ and GLSL
// (STYLE.md 11). C++ includes this file too, so keep it to #define lines.
// An entry is one uint: 0 = not resident; RESIDENT | x | y << 8 | z << 16
// = the brick's voxels are in the atlas slot at slot coordinates (x, y, z)
// (shifts, not a division of the slot index: integer division is slow on
// SIMD rasterisers); CONSTANT | value = every voxel the brick
// covers samples as value / 65535 (texel units); EMPTY is added to a
// constant entry whose brick is fully transparent under the current TF.
#define BRICK_PAGE_MISSING 0u
#define BRICK_PAGE_RESIDENT 0x80000000u
#define BRICK_PAGE_CONSTANT 0x40000000u
#define BRICK_PAGE_EMPTY 0x20000000u
#define BRICK_PAGE_SLOT_MASK 0x00FFFFFFu
#define BRICK_PAGE_SLOT_BITS 8
#define BRICK_PAGE_SLOT_AXIS_MASK 0xFFu
#define BRICK_PAGE_VALUE_MASK 0x0000FFFFu
#define BRICK_MAX_LEVELS 24
// Empty-space cells inside a brick (BrickCells): the interior is cut into
// BRICK_CELLS^3 cells (62 / 8 = 7.75 voxels, near the unbricked renderer's
// 8^3 blocks), one bit each, BRICK_CELL_WORDS uints per brick.
#define BRICK_CELLS 8
#define BRICK_CELL_WORDS 16
