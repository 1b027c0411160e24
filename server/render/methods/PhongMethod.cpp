#include "render/methods/PhongMethod.h"

#include "obscura/render/RenderContext.h"
#include "render/RaycastPass.h"
#include "render/GradientSource.h"
#include "render/Reconstruction.h"

namespace obscura {

const std::vector<ParameterSpec>& PhongMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"ambient", ParameterType::Float, 0.0, 1.0, {0.25}, {}, "Ambient reflection"},
        {"diffuse", ParameterType::Float, 0.0, 2.0, {0.75}, {}, "Diffuse (Lambert) reflection"},
        {"specular", ParameterType::Float, 0.0, 2.0, {0.35}, {}, "Specular reflection"},
        {"shininess", ParameterType::Float, 1.0, 256.0, {32.0}, {}, "Blinn-Phong exponent"},
        {"fadeLow",
         ParameterType::Float,
         0.0,
         0.5,
         {0.004},
         {},
         "Gradient magnitude (per voxel, f in [0,1]) below which shading is off"},
        {"fadeHigh",
         ParameterType::Float,
         0.0,
         0.5,
         {0.04},
         {},
         "Gradient magnitude above which shading is fully on"},
        {"passes",
         ParameterType::Int,
         1.0,
         16.0,
         {1.0},
         {},
         "Jittered passes averaged per frame (ray starts stratified over the step)"},
        reconstructionParameter(),
        gradientsParameter(),
    };
    return schema;
}

std::vector<StructureDeclaration> PhongMethod::structures() const {
    return raycastStructures(RaycastShading::Phong);
}

Status PhongMethod::render(RenderContext& context, FrameTarget& target) {
    return drawRaycast(context, target, RaycastShading::Phong,
                       phongParametersFrom(context.scene().parameters));
}

}  // namespace obscura
