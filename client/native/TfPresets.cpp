#include "TfPresets.h"

namespace obscura::native {

std::span<const TfPreset> tfPresets() {
    static const std::vector<TfPreset> presets{
        {"grayscale",
         {{0.0, {0.0, 0.0, 0.0, 0.0}}, {0.1, {0.0, 0.0, 0.0, 0.0}}, {1.0, {1.0, 1.0, 1.0, 0.8}}}},
        {"bone",
         {{0.0, {0.0, 0.0, 0.0, 0.0}},
          {0.4, {0.0, 0.0, 0.0, 0.0}},
          {0.5, {0.9, 0.8, 0.65, 0.35}},
          {0.7, {0.98, 0.94, 0.86, 0.8}},
          {1.0, {1.0, 1.0, 1.0, 0.95}}}},
        {"soft-tissue",
         {{0.0, {0.0, 0.0, 0.0, 0.0}},
          {0.12, {0.0, 0.0, 0.0, 0.0}},
          {0.25, {0.8, 0.4, 0.3, 0.04}},
          {0.45, {0.9, 0.6, 0.5, 0.1}},
          {0.6, {0.95, 0.9, 0.8, 0.6}},
          {1.0, {1.0, 1.0, 1.0, 0.9}}}},
        {"hot-metal",
         {{0.0, {0.0, 0.0, 0.0, 0.0}},
          {0.2, {0.5, 0.0, 0.0, 0.0}},
          {0.5, {0.9, 0.3, 0.0, 0.2}},
          {0.8, {1.0, 0.8, 0.2, 0.6}},
          {1.0, {1.0, 1.0, 0.9, 0.9}}}},
    };
    return presets;
}

const TfPreset* findTfPreset(std::string_view name) {
    for (const TfPreset& preset : tfPresets())
        if (preset.name == name) return &preset;
    return nullptr;
}

protocol::SetTransferFunction tfMessage(const TfPreset& preset) {
    protocol::SetTransferFunction message;
    message.domain = protocol::TfDomain::Normalized;
    message.points = preset.points;
    return message;
}

}  // namespace obscura::native
