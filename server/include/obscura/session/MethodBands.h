#pragma once
// Methods that spread each batch over several frames, a band of rows per
// frame (the reference renderers' `stepsPerFrame`, docs/RENDERING.md), bound
// their bands by a count of steps, not by time: with the default a 2048²
// reference-ao band held the render thread for up to 2 s on llvmpipe. Here
// the session's own measured time per step turns the slice budget into
// steps, so such a band, too, takes about one slice (FrameScheduler.h rule
// 5). CPU only; unit-tested in tests/unit/SlicePlannerTest.cpp.
#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "obscura/render/MethodParameters.h"
#include "obscura/session/SlicePlanner.h"

namespace obscura {

// The parameter that names a method's steps per frame.
inline constexpr const char* BAND_STEPS_PARAMETER = "stepsPerFrame";

// The steps per frame that fit `budget` by `cost` (nanoseconds per step),
// within the parameter's range and never above `ceiling` (the user's own
// value). Nothing before the first measurement or without a budget.
std::optional<double> bandStepsForBudget(const SliceCost& cost, double ceiling, double minimum,
                                         std::chrono::nanoseconds budget);

// Sets `values`' steps per frame to fit `budget` when the method has the
// parameter (`schema`); the user's value (or the default) stays the ceiling.
void fitBandsToBudget(const std::vector<ParameterSpec>& schema, ParameterValues& values,
                      const SliceCost& cost, std::chrono::nanoseconds budget);

// The steps a frame of such a method drew (its stat "bandSteps": the
// band's pixels times samples per pixel times steps per ray); zero for a
// frame of any other method or one that drew nothing.
double bandSteps(const std::map<std::string, double>& stats);

// What the input that asked for the frame costs in all: the frame's time
// times its batch's bands (the batch one input starts), or just its time.
std::chrono::nanoseconds inputCostOf(const std::map<std::string, double>& stats,
                                     std::chrono::nanoseconds took);

}  // namespace obscura
