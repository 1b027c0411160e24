#pragma once
// How the ray casters reconstruct the volume between voxels: the
// `reconstruction` parameter shared by the methods that read the scalar (or
// gradient) volume per sample (docs/methods/baselines.md "Reconstruction";
// shaders/common_bspline.glsl).
#include <vector>

#include "obscura/gpu/ShaderSource.h"
#include "obscura/render/MethodParameters.h"
#include "obscura/volume/Volume.h"

namespace obscura {

enum class Reconstruction {
    Trilinear,     // one trilinear fetch (C0)
    Bspline,       // tricubic B-spline, 8 fetches (C2)
    BsplineThick,  // cubic B-spline along the thick axis only, 2 fetches
};

// The schema entry, for methods to list in their parameters().
ParameterSpec reconstructionParameter();

// The method's choice; Trilinear where its schema has no such parameter.
Reconstruction reconstructionOf(const ParameterValues& values);

// The thick axis of `volume` for BsplineThick: the one of largest spacing
// where it exceeds the smallest by more than 25 %, else -1 (isotropic
// enough: trilinear).
int thickAxis(const Volume& volume);

// The shader defines of common_bspline.glsl's textureVolume().
std::vector<ShaderDefine> reconstructionDefines(Reconstruction reconstruction,
                                                const Volume& volume);

}  // namespace obscura
