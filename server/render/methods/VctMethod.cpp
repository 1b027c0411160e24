#include "render/methods/VctMethod.h"

#include "render/ao/VolumeAoPass.h"

namespace obscura {

const std::vector<ParameterSpec>& VctMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = [] {
        std::vector<ParameterSpec> list = {
            {"cones", ParameterType::Int, 1.0, 16.0, {6.0}, {}, "Cones per shaded point"},
            {"aperture",
             ParameterType::Float,
             10.0,
             120.0,
             {60.0},
             {},
             "Full cone angle in degrees (6 cones of 60 degrees tile the hemisphere roughly)"},
            {"coneStep",
             ParameterType::Float,
             0.25,
             2.0,
             {0.5},
             {},
             "Step along a cone as a fraction of its diameter"},
        };
        for (ParameterSpec& spec : commonAoParameters(/*defaultBlurRadius=*/2))
            list.push_back(std::move(spec));
        return list;
    }();
    return schema;
}

std::vector<StructureDeclaration> VctMethod::structures() const {
    return volumeAoStructures(/*mipmapped=*/true);
}

Status VctMethod::render(RenderContext& context, FrameTarget& target) {
    const ParameterValues& v = context.scene().parameters;
    VolumeAoSettings s = readCommonAoSettings(v);
    s.kind = VolumeAoKind::Cones;
    s.directions = static_cast<int>(v.number("cones"));
    s.apertureDegrees = v.number("aperture");
    s.coneStep = v.number("coneStep");
    s.skipEmpty = false;
    return drawVolumeAo(context, target, s);
}

}  // namespace obscura
