#include "render/methods/VaoMethod.h"

#include "render/ao/VolumeAoPass.h"

namespace obscura {

const std::vector<ParameterSpec>& VaoMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = [] {
        std::vector<ParameterSpec> list = {
            {"rays", ParameterType::Int, 1.0, 64.0, {16.0}, {}, "N: AO rays per shaded point"},
            {"steps", ParameterType::Int, 1.0, 64.0, {12.0}, {}, "M: steps per AO ray"},
            {"skipEmpty",
             ParameterType::Bool,
             0.0,
             1.0,
             {1.0},
             {},
             "AO rays leap over empty bricks with the occupancy grid (same image, less work)"},
        };
        for (ParameterSpec& spec : commonAoParameters(/*defaultBlurRadius=*/2))
            list.push_back(std::move(spec));
        return list;
    }();
    return schema;
}

std::vector<StructureDeclaration> VaoMethod::structures() const {
    return volumeAoStructures(/*mipmapped=*/false);
}

Status VaoMethod::render(RenderContext& context, FrameTarget& target) {
    const ParameterValues& v = context.scene().parameters;
    VolumeAoSettings s = readCommonAoSettings(v);
    s.kind = VolumeAoKind::Rays;
    s.directions = static_cast<int>(v.number("rays"));
    s.steps = static_cast<int>(v.number("steps"));
    s.skipEmpty = v.flag("skipEmpty");
    return drawVolumeAo(context, target, s);
}

}  // namespace obscura
