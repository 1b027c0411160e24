#include "render/methods/EmissionAbsorptionMethod.h"

#include "render/RaycastPass.h"

namespace obscura {

const std::vector<ParameterSpec>& EmissionAbsorptionMethod::parameters() const {
    static const std::vector<ParameterSpec> none;
    return none;
}

std::vector<StructureDeclaration> EmissionAbsorptionMethod::structures() const {
    return {
        {"scalar volume", INVALIDATED_BY_VOLUME, "1 B/voxel (8-bit) or 2 B/voxel"},
        {"transfer-function table", INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_STEP,
         "64 KiB"},
        {"brick min/max", INVALIDATED_BY_VOLUME, "8 B per 8^3 brick (host)"},
        {"occupancy grid", INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION,
         "1 B per 8^3 brick"},
    };
}

Status EmissionAbsorptionMethod::render(RenderContext& context, FrameTarget& target) {
    return drawRaycast(context, target, RaycastShading::None);
}

}  // namespace obscura
