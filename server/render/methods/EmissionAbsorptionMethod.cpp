#include "render/methods/EmissionAbsorptionMethod.h"

#include "render/RaycastPass.h"

namespace obscura {

const std::vector<ParameterSpec>& EmissionAbsorptionMethod::parameters() const {
    static const std::vector<ParameterSpec> none;
    return none;
}

std::vector<StructureDeclaration> EmissionAbsorptionMethod::structures() const {
    return raycastStructures(RaycastShading::None);
}

Status EmissionAbsorptionMethod::render(RenderContext& context, FrameTarget& target) {
    return drawRaycast(context, target, RaycastShading::None);
}

}  // namespace obscura
