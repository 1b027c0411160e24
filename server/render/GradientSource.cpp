#include "render/GradientSource.h"

namespace obscura {

ParameterSpec gradientsParameter() {
    return {"gradients",
            ParameterType::Enum,
            0.0,
            0.0,
            {0.0},
            {"auto", "stored", "on-the-fly"},
            "Where shading takes the gradient from: a stored gradient volume (one fetch per "
            "sample, 4x the data's bytes), central differences on the fly (six fetches per "
            "visible sample, no memory), or auto: stored while it fits half the GPU budget"};
}

GradientSource gradientSourceOf(const ParameterValues& values) {
    const int index = static_cast<int>(values.numberIf("gradients").value_or(0.0));
    if (index == 1) return GradientSource::Stored;
    if (index == 2) return GradientSource::OnTheFly;
    return GradientSource::Auto;
}

std::size_t gradientVolumeBytes(const Volume& volume) {
    const std::size_t texelBytes = volume.type == ScalarType::UInt8 ? 4 : 8;
    return static_cast<std::size_t>(volume.dims.x) * static_cast<std::size_t>(volume.dims.y) *
           static_cast<std::size_t>(volume.dims.z) * texelBytes;
}

bool gradientsOnTheFly(GradientSource source, const Volume& volume, std::size_t budgetBytes) {
    if (source != GradientSource::Auto) return source == GradientSource::OnTheFly;
    return static_cast<double>(gradientVolumeBytes(volume)) >
           GRADIENT_BUDGET_SHARE * static_cast<double>(budgetBytes);
}

}  // namespace obscura
