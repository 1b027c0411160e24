#pragma once
// Built-in volumes generated in code so the server runs without any files.
#include <string_view>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// 3D Shepp-Logan head phantom (Kak & Slaney ellipsoids, modified contrast)
// with small disconnected spheres beside it; uint8, `size`^3 voxels.
// Index axes are the phantom's x, y, z over [-1,1]. Values (uint8):
//   0 air and ventricles, ~51 brain, ~25-102 the small inner structures,
//   255 skull; spheres outside the head at 102, 153, 204 and 255.
// Edges are anti-aliased over about one voxel.
Volume makeSheppLoganPhantom(int size = 128);

// Structure ids of makeSheppLoganPhantom(size) (same dims), uint8: 0 air,
// 1 skull, 2 brain, 3-4 ventricles, 5-10 the small inner structures in
// Kak & Slaney's order, 11-14 the spheres beside the head; a voxel takes the
// last listed ellipsoid that contains its centre.
Volume makeSheppLoganLabels(int size = 128);

// Volumetric Cornell box: coloured walls are encoded as distinct scalar
// ranges (left wall, right wall, the rest), a sphere and a box inside; uint8.
// Index x runs left to right, y floor to ceiling, z from the open front
// (z = 0) to the back wall. Walls are about size/32 voxels thick (at least 2).
// Every surface is a one-voxel linear ramp from 0 up to the material value,
// so ramp voxels take values below it: transfer functions should map narrow
// windows (about +-10) around the values below, e.g. 50-70 red, 110-130
// green, 170-190 white, 220-240 sphere, 245-255 box. Where two materials
// touch, the higher value wins.
struct CornellValues {
    static constexpr int EMPTY = 0;
    static constexpr int LEFT_WALL = 60;    // red in the preset
    static constexpr int RIGHT_WALL = 120;  // green
    static constexpr int WHITE = 180;       // back wall, floor, ceiling
    static constexpr int SPHERE = 230;
    static constexpr int BOX = 250;
};
Volume makeCornellBox(int size = 128);

// The same box with hard edges: a voxel at least half covered by a material
// (by makeCornellBox's ramp) is that material, any other is 0, so every
// voxel holds exactly one of the CornellValues (clean histograms; no ramp
// voxel of a brighter object inside a darker one's band). Trilinear
// sampling still passes through every value between air and a material, so
// a narrow band still paints thin shells on brighter objects, about half
// as many pixels as with makeCornellBox (LhistGLTest).
Volume makeHardCornellBox(int size = 128);

// "demo:chest-ct" (ChestCtPhantom.h; sizes below 16 become 16), "demo:phantom",
// "demo:phantom-labels", "demo:cornell", "demo:cornell-hard"
// (optionally "demo:phantom:64" for a size, 1..512; default 128). Sizes outside 1..512 and unknown
// names are errors.
Result<Volume> makeDemoVolume(std::string_view spec);

}  // namespace obscura
