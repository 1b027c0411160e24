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
// readback cost the same however few its rows, and a frame this small is
// drawn whole.
inline constexpr double SLICE_MIN_PIXELS = 16384.0;

// Rows of `width` pixels for the next slice, 1..rowsLeft: as many as fit
// `budget` by `cost`'s estimate. A budget of zero means no slicing (all rows).
int sliceRows(const SliceCost& cost, int width, int rowsLeft, double stepVoxels,
              std::chrono::nanoseconds budget);

// Methods that draw a frame as a sweep of slices over every pixel (dos,
// mdos: Scene::sweep) are sliced by steps of the sweep instead: `cost` then
// learns nanoseconds per pixel and step (SliceCost::add with pixels times
// steps and stepVoxels 1). Without a measurement a turn draws this many
// pixel-steps, and never fewer than the minimum (a small frame's whole
// sweep is one turn).
inline constexpr double SWEEP_PROBE_PIXEL_STEPS = 1 << 20;
inline constexpr double SWEEP_MIN_PIXEL_STEPS = 1 << 20;

// Steps of the sweep for the next turn over `pixels`, at least 1: as many
// as fit `budget` by `cost`'s estimate. 0 (the whole sweep) for a budget of
// zero.
int sweepSteps(const SliceCost& cost, double pixels, std::chrono::nanoseconds budget);

}  // namespace obscura
