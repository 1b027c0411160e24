#include "obscura/render/RenderMethod.h"

#include <nlohmann/json.hpp>

#include "render/methods/Dsat3dMethod.h"
#include "render/methods/EmissionAbsorptionMethod.h"
#include "render/methods/LhistMethod.h"
#include "render/methods/LightVolumeMethod.h"
#include "render/methods/PhongMethod.h"
#include "render/methods/ReferenceAoMethod.h"
#include "render/methods/ReferenceBleedMethod.h"
#include "render/methods/ReferenceLightMethod.h"
#include "render/methods/SliceMethod.h"
#include "render/methods/VaoMethod.h"
#include "render/methods/VctMethod.h"
#include "render/methods/VomMethod.h"

namespace obscura {

nlohmann::json RenderMethod::describe() const {
    nlohmann::json structureList = nlohmann::json::array();
    for (const StructureDeclaration& s : structures()) {
        nlohmann::json by = nlohmann::json::array();
        const std::pair<unsigned, const char*> flags[] = {
            {INVALIDATED_BY_VOLUME, "volume"},     {INVALIDATED_BY_TRANSFER_FUNCTION, "tf"},
            {INVALIDATED_BY_LIGHT, "light"},       {INVALIDATED_BY_CAMERA, "camera"},
            {INVALIDATED_BY_VIEWPORT, "viewport"}, {INVALIDATED_BY_PARAMETERS, "parameters"},
            {INVALIDATED_BY_STEP, "step"}};
        for (const auto& [bit, label] : flags)
            if (s.invalidatedBy & bit) by.push_back(label);
        structureList.push_back({{"name", s.name}, {"invalidatedBy", by}, {"memory", s.memory}});
    }
    return {{"name", name()},
            {"description", description()},
            {"parameters", schemaToJson(parameters())},
            {"structures", structureList}};
}

std::vector<std::unique_ptr<RenderMethod>> createBuiltinMethods() {
    std::vector<std::unique_ptr<RenderMethod>> methods;
    methods.push_back(std::make_unique<EmissionAbsorptionMethod>());
    methods.push_back(std::make_unique<PhongMethod>());
    methods.push_back(std::make_unique<ReferenceAoMethod>());
    methods.push_back(std::make_unique<ReferenceLightMethod>());
    methods.push_back(std::make_unique<VomMethod>());
    methods.push_back(std::make_unique<Dsat3dMethod>());
    methods.push_back(std::make_unique<LightVolumeMethod>());
    methods.push_back(std::make_unique<SliceMethod>(SliceShading::Plain));
    methods.push_back(std::make_unique<SliceMethod>(SliceShading::HeadlightOcclusion));
    methods.push_back(std::make_unique<SliceMethod>(SliceShading::DirectionalOcclusion));
    methods.push_back(std::make_unique<VaoMethod>());
    methods.push_back(std::make_unique<VctMethod>());
    methods.push_back(std::make_unique<LhistMethod>());
    methods.push_back(std::make_unique<ReferenceBleedMethod>());
    return methods;
}

}  // namespace obscura
