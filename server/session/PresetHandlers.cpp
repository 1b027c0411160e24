// list_presets: the server's transfer-function presets, the one list every
// client shows (web, native, CLI keep none of their own). Each goes out in
// set_tf's shape, so a client applies one by sending it back.
#include "obscura/render/TfPresetLibrary.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace {

protocol::TfPreset toProtocol(const TfPresetInfo& preset) {
    protocol::TfPreset out;
    out.name = preset.name;
    out.description = preset.description;
    out.modality = preset.modality;
    out.domain = preset.dataDomain ? protocol::TfDomain::Data : protocol::TfDomain::Normalized;
    for (const TfPoint& p : preset.points)
        out.points.push_back({p.value, {p.rgba.r, p.rgba.g, p.rgba.b, p.rgba.a}});
    return out;
}

}  // namespace

void Session::on(std::uint32_t seq, const protocol::ListPresets&) {
    auto presets = builtInPresets();
    if (!presets) return sendError(seq, protocol::ErrorCode::Internal, presets.message());
    protocol::Presets reply{seq, {}};
    for (const TfPresetInfo& preset : *presets) reply.presets.push_back(toProtocol(preset));
    sendMessage(reply);
}

}  // namespace obscura
