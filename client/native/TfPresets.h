#pragma once
// Transfer-function presets the client offers (set_tf, normalized domain).
// The server picks its own default per modality on open_dataset; these are
// the alternatives a user switches to.
#include <span>
#include <string_view>
#include <vector>

#include "obscura/protocol/ClientMessages.h"

namespace obscura::native {

struct TfPreset {
    std::string_view name;
    std::vector<protocol::TfPoint> points;
};

std::span<const TfPreset> tfPresets();
const TfPreset* findTfPreset(std::string_view name);
protocol::SetTransferFunction tfMessage(const TfPreset& preset);

}  // namespace obscura::native
