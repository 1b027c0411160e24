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

// A slice may run over the budget by this factor rather than leave a tail:
// a 512² phong frame of 35 ms under a 30 ms budget was drawn as 30 ms and
// then 5 ms, the second paying a whole turn's set-up and readback.
inline constexpr double SLICE_TAIL_TOLERANCE = 1.25;

// Rows of `width` pixels for the next slice, 1..rowsLeft: as many as fit
// `budget` by `cost`'s estimate, or all that are left when they fit within
// SLICE_TAIL_TOLERANCE of it. A budget of zero means no slicing (all rows).
int sliceRows(const SliceCost& cost, int width, int rowsLeft, double stepVoxels,
              std::chrono::nanoseconds budget);

}  // namespace obscura
