#include "render/methods/ReferenceLightMethod.h"

#include <algorithm>
#include <cmath>

#include "obscura/render/RenderContext.h"
#include "render/Reconstruction.h"

namespace obscura {

const std::vector<ParameterSpec>& ReferenceLightMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"ambient",
         ParameterType::Float,
         0.0,
         1.0,
         {0.0},
         {},
         "Unshadowed ambient term: adds ambient * the emission-absorption colour"},
        {"shadowStepVoxels",
         ParameterType::Float,
         0.1,
         4.0,
         {1.0},
         {},
         "Quadrature step of the shadow rays in voxels (jittered: unbiased optical depth)"},
        {"samplesPerFrame",
         ParameterType::Int,
         1.0,
         64.0,
         {4.0},
         {},
         "Shadow rays per pixel added by each frame (one batch of opacity-stratified points)"},
        {"stepsPerFrame",
         ParameterType::Int,
         65536.0,
         268435456.0,
         {8388608.0},
         {},
         "Shadow-ray steps one frame may take (pixels x samplesPerFrame x steps per ray), bounding "
         "its "
         "cost: a costlier batch is split into bands of rows drawn on successive frames"},
        {"samples",
         ParameterType::Int,
         1.0,
         1048576.0,
         {1024.0},
         {},
         "Shadow rays per pixel after which accumulation stops (raising it continues)"},
        reconstructionParameter(),
    };
    return schema;
}

std::vector<StructureDeclaration> ReferenceLightMethod::structures() const {
    return referenceStructures(/*dependsOnLight=*/true);
}

Status ReferenceLightMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;
    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    ReferencePassSetup setup = referencePassSetup(name(), "reference_light.frag", v);
    setup.dependsOnLight = true;
    // A shadow ray runs half the box diagonal on average.
    setup.stepsPerRay = static_cast<std::uint64_t>(
        std::max(1.0, std::ceil(0.5 * glm::length(glm::dvec3(scene.boxSize())) /
                                (v.number("shadowStepVoxels") * minSpacing))));
    // The shaders work in the volume's local frame (see setRayUniforms).
    const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
    const Light& light = scene.light;
    // Headlight: from the camera along the view direction, as in RaycastPass.
    glm::vec3 toLight = -scene.camera.forward();
    if (light.type == LightType::Directional) toLight = -glm::normalize(light.direction);
    return mPass.draw(context, target, setup, [&](const GlProgram& p) {
        p.set("uPointLight", light.type == LightType::Point ? 1 : 0);
        p.set("uToLight", toLocal * toLight);
        p.set("uLightPosition", toLocal * light.position);
        p.set("uLightColor", light.color * light.intensity);
        p.set("uShadowStep", static_cast<float>(v.number("shadowStepVoxels") * minSpacing));
        p.set("uAmbient", static_cast<float>(v.number("ambient")));
    });
}

}  // namespace obscura
