#pragma once
// Where the lit ray casters take the gradient from: the `gradients` parameter
// shared by the methods that shade with it (issue 17: compact structures;
// docs/methods/baselines.md "Gradients").
//   stored      the gradient volume (gradient_build.comp): one fetch per
//               sample, 4 (8-bit data) or 8 (16-bit) bytes per voxel beside
//               the scalar's 1 or 2, so phong's structures are 5x the data;
//   on-the-fly  central differences of the scalar texture, six more fetches
//               per sample that the transfer function makes visible; no
//               structure beyond the scalar;
//   auto        stored while the gradient volume fits GRADIENT_BUDGET_SHARE
//               of the GPU budget, on the fly beyond it.
#include <cstddef>

#include "obscura/render/MethodParameters.h"
#include "obscura/volume/Volume.h"

namespace obscura {

enum class GradientSource { Auto, Stored, OnTheFly };

// The share of the GPU budget the gradient volume may take under `auto`. It
// is the structure every lit frame reads; the rest is left to the scalar
// texture and the methods' own structures.
constexpr double GRADIENT_BUDGET_SHARE = 0.5;

// The schema entry, for methods to list in their parameters().
ParameterSpec gradientsParameter();

// The method's choice; Auto where its schema has no such parameter.
GradientSource gradientSourceOf(const ParameterValues& values);

// GPU bytes of the gradient volume of `volume` (RGBA8 or RGBA16).
std::size_t gradientVolumeBytes(const Volume& volume);

// Whether a lit frame of `volume` computes its gradient on the fly.
bool gradientsOnTheFly(GradientSource source, const Volume& volume, std::size_t budgetBytes);

}  // namespace obscura
