#include "render/methods/EmissionAbsorptionMethod.h"

#include "render/RaycastPass.h"
#include "render/Reconstruction.h"

namespace obscura {

const std::vector<ParameterSpec>& EmissionAbsorptionMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {reconstructionParameter()};
    return schema;
}

std::vector<StructureDeclaration> EmissionAbsorptionMethod::structures() const {
    return raycastStructures(RaycastShading::None);
}

Status EmissionAbsorptionMethod::render(RenderContext& context, FrameTarget& target) {
    return drawRaycast(context, target, RaycastShading::None);
}

}  // namespace obscura
