#include "render/Reconstruction.h"

#include <algorithm>
#include <string>

namespace obscura {

ParameterSpec reconstructionParameter() {
    return {"reconstruction",
            ParameterType::Enum,
            0.0,
            0.0,
            {0.0},
            {"trilinear", "bspline", "bspline-thick"},
            "Volume reconstruction between voxels: trilinear (1 fetch), cubic B-spline (8 "
            "fetches; smooth, no terraces along thick slices, detail smoothed by about a voxel), "
            "or B-spline along the thick axis of anisotropic data only (2 fetches)"};
}

Reconstruction reconstructionOf(const ParameterValues& values) {
    const int index = static_cast<int>(values.numberIf("reconstruction").value_or(0.0));
    if (index == 1) return Reconstruction::Bspline;
    if (index == 2) return Reconstruction::BsplineThick;
    return Reconstruction::Trilinear;
}

int thickAxis(const Volume& volume) {
    const glm::dvec3 s = volume.spacing;
    const double smallest = std::min({s.x, s.y, s.z});
    int axis = 0;
    for (int k = 1; k < 3; ++k)
        if (s[k] > s[axis]) axis = k;
    return s[axis] > 1.25 * smallest ? axis : -1;
}

std::vector<ShaderDefine> reconstructionDefines(Reconstruction reconstruction,
                                                const Volume& volume) {
    if (reconstruction == Reconstruction::Bspline) return {{"RECONSTRUCTION_BSPLINE", "1"}};
    if (reconstruction == Reconstruction::BsplineThick) {
        const int axis = thickAxis(volume);
        if (axis >= 0) return {{"RECONSTRUCTION_BSPLINE_AXIS", std::to_string(axis)}};
    }
    return {};
}

}  // namespace obscura
