#pragma once
// How much of a frame the next slice draws, so that one slice holds the
// render thread for about the slice budget (config `slice_budget_ms`). The
// cost model is the session's own measurements: render time is taken to
// grow with pixels times samples per ray (1 / stepVoxels), and the constant
// is a running average over its recent frames and slices, so that a method
// or camera change is learnt within a few slices. CPU only; unit-tested in
// tests/unit/SlicePlannerTest.cpp.
#include <chrono>
#include <optional>

namespace obscura {

class SliceCost {
  public:
    // A frame or slice of `pixels` at `stepVoxels` took `took`.
    void add(std::chrono::nanoseconds took, double pixels, double stepVoxels);
    // Nanoseconds per pixel at one sample per voxel; nothing before the
    // first measurement.
    std::optional<double> nsPerPixelSample() const { return mEstimate; }

  private:
    std::optional<double> mEstimate;
};

// Without a measurement, a slice draws at most this many pixels: a probe
// cheap enough on any renderer, after which the estimate exists.
inline constexpr double SLICE_PROBE_PIXELS = 65536.0;

// Nor fewer than this, whatever the estimate: a band's draw set-up and
// readback cost the same however few its rows, and a frame this small
// (64x64) is drawn whole. Not more: a 1024-wide screenshot of four passes
// costs 3 ms a row on llvmpipe, so a floor of 16 rows (16384 pixels) made
// every slice 50 ms under a 20 ms budget.
inline constexpr double SLICE_MIN_PIXELS = 4096.0;

// A slice may run over the budget by this factor rather than leave a tail:
// a 512² phong frame of 35 ms under a 30 ms budget was drawn as 30 ms and
// then 5 ms, the second paying a whole turn's set-up and readback.
inline constexpr double SLICE_TAIL_TOLERANCE = 1.25;

// Rows of `width` pixels for the next slice, 1..rowsLeft: as many as fit
// `budget` by `cost`'s estimate, or all that are left when they fit within
// SLICE_TAIL_TOLERANCE of it. A budget of zero means no slicing (all rows).
int sliceRows(const SliceCost& cost, int width, int rowsLeft, double stepVoxels,
              std::chrono::nanoseconds budget);

// Methods that draw a frame as a sweep of slices over every pixel (dos,
// mdos: Scene::sweep) are sliced by steps of the sweep instead, a step
// being one band of rows of one slice: `cost` then learns nanoseconds per
// pixel and step (SliceCost::add with pixels times steps and stepVoxels 1).
// Without a measurement a turn draws this many pixel-steps (and a slice is
// cut into bands of at most this many pixels); never fewer than the
// minimum, so a small frame's whole sweep is one turn.
inline constexpr double SWEEP_PROBE_PIXEL_STEPS = 65536.0;
inline constexpr double SWEEP_MIN_PIXEL_STEPS = 262144.0;
inline constexpr int SWEEP_MAX_BANDS = 1024;  // Scene::sweep's limit

// Bands of rows per slice for a sweep that begins now over `width` x
// `height` pixels, 1..min(height, SWEEP_MAX_BANDS): 1 when a slice takes at
// most half the budget by `cost`'s estimate, else enough that a band does.
int sweepBands(const SliceCost& cost, int width, int height, std::chrono::nanoseconds budget);

// Steps of `stepPixels` each for the next turn, at least 1: as many as fit
// `budget` by `cost`'s estimate. 0 (the whole sweep) for a budget of zero.
int sweepSteps(const SliceCost& cost, double stepPixels, std::chrono::nanoseconds budget);

}  // namespace obscura
