#include "obscura/render/TfPresetLibrary.h"

#include <nlohmann/json.hpp>

#include "obscura/util/EmbeddedFile.h"

namespace obscura {

namespace {

// Below this a CT's range reaches air: its values are Hounsfield units.
constexpr double HU_AIR_THRESHOLD = -500.0;

Result<TfPresetInfo> parsePreset(const EmbeddedFile& file) {
    const std::string where = "builtInPresets(): " + std::string(file.path);
    const nlohmann::json json = nlohmann::json::parse(file.contents, nullptr, false);
    if (json.is_discarded() || !json.is_object()) return makeError(where + ": invalid JSON");
    // Data-domain values pass through unchanged over the range [0, 1].
    auto tf = TransferFunction::fromJson(json, {0.0, 1.0});
    if (!tf) return makeError(where + ": " + tf.message());
    TfPresetInfo preset;
    preset.name = json.value("name", std::string());
    preset.description = json.value("description", std::string());
    preset.modality = json.value("modality", std::string());
    preset.dataDomain = json.value("domain", std::string("normalized")) == "data";
    preset.points = tf->points();
    if (preset.name + ".json" != file.path)
        return makeError(where + ": name '" + preset.name + "' differs from the file name");
    return preset;
}

}  // namespace

Result<std::vector<TfPresetInfo>> builtInPresets() {
    std::vector<TfPresetInfo> presets;
    for (const EmbeddedFile& file : embeddedPresets()) {
        auto preset = parsePreset(file);
        if (!preset) return preset.error();
        presets.push_back(std::move(*preset));
    }
    return presets;
}

std::string defaultPresetFor(const Volume& volume) {
    if (volume.name.find("cornell") != std::string::npos) return "cornell";
    if (volume.modality == "CT")
        return volume.valueRange().min <= HU_AIR_THRESHOLD ? "ct-skin-bone" : "ct-bone";
    if (volume.modality == "MR") return "mri-brain";
    return "generic";
}

}  // namespace obscura
