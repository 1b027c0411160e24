#include "render/methods/ReferenceAoMethod.h"

#include <algorithm>
#include <cmath>

#include "obscura/render/RenderContext.h"
#include "render/Reconstruction.h"

namespace obscura {

const std::vector<ParameterSpec>& ReferenceAoMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"radius",
         ParameterType::Float,
         0.0,
         128.0,
         {16.0},
         {},
         "Obscurance radius R in voxels of the smallest spacing (0: no obscurance)"},
        {"domain",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"sphere", "hemisphere"},
         "Directions over the sphere, or the hemisphere about the outward gradient normal (the "
         "sphere where f is flat)"},
        {"mode",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"first-hit", "every-sample"},
         "Shade the first point where the accumulated opacity reaches the threshold, or every "
         "sample weighted by its compositing weight"},
        {"threshold", ParameterType::Float, 0.001, 0.99, {0.5}, {}, "First-hit opacity threshold"},
        {"origin",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"first-hit", "surface"},
         "first-hit mode: the obscurance rays start at the first hit (the volumetric obscurance "
         "of that point, the layer the primary ray crossed included), or just outside the "
         "medium it lies in (the last zero-opacity primary sample before it, hemisphere about "
         "the medium boundary's normal: the visible surface's obscurance)"},
        {"output",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"shaded", "ao"},
         "The DVR colour modulated by ambient visibility, or the visibility 1 - obscurance as "
         "grey (1 where there is no shaded point)"},
        {"aoStepVoxels",
         ParameterType::Float,
         0.1,
         4.0,
         {0.5},
         {},
         "Quadrature step of the obscurance rays in voxels (jittered: unbiased optical depth)"},
        {"samplesPerFrame",
         ParameterType::Int,
         1.0,
         64.0,
         {16.0},
         {},
         "Directions per pixel added by each frame (one stratified batch): bounds a frame's cost"},
        {"stepsPerFrame",
         ParameterType::Int,
         65536.0,
         268435456.0,
         {8388608.0},
         {},
         "AO-ray steps one frame may take (pixels x samplesPerFrame x steps per ray), bounding its "
         "cost: a costlier batch is split into bands of rows drawn on successive frames"},
        {"samples",
         ParameterType::Int,
         1.0,
         1048576.0,
         {4096.0},
         {},
         "Directions per pixel after which accumulation stops (raising it continues)"},
        reconstructionParameter(),
    };
    return schema;
}

std::vector<StructureDeclaration> ReferenceAoMethod::structures() const {
    return referenceStructures(/*dependsOnLight=*/false);
}

Status ReferenceAoMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;
    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    ReferencePassSetup setup = referencePassSetup(name(), "reference_ao.frag", v);
    setup.stepsPerRay = static_cast<std::uint64_t>(
        std::max(1.0, std::ceil(v.number("radius") / v.number("aoStepVoxels"))));
    return mPass.draw(context, target, setup, [&](const GlProgram& p) {
        p.set("uRadius", static_cast<float>(v.number("radius") * minSpacing));
        p.set("uAoStep", static_cast<float>(v.number("aoStepVoxels") * minSpacing));
        p.set("uHemisphere", v.number("domain") == 1.0 ? 1 : 0);
        p.set("uEverySample", v.number("mode") == 1.0 ? 1 : 0);
        p.set("uThreshold", static_cast<float>(v.number("threshold")));
        p.set("uOutputAo", v.number("output") == 1.0 ? 1 : 0);
        p.set("uSurfaceOrigin", v.number("origin") == 1.0 ? 1 : 0);
    });
}

}  // namespace obscura
