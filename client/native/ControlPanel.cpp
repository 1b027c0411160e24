#include "ControlPanel.h"

#include <cmath>
#include <numbers>

#include <imgui.h>

#include "StreamDecoder.h"
#include "obscura/protocol/ParameterValidation.h"

namespace obscura::native {
namespace {

namespace p = protocol;

void tooltip(const nlohmann::json& spec) {
    if (ImGui::IsItemHovered() && spec.contains("help") && spec["help"].is_string())
        ImGui::SetTooltip("%s", spec["help"].get<std::string>().c_str());
}

// The schema's defaults, in the shape set_method sends.
nlohmann::json defaultParameters(const nlohmann::json& schema) {
    nlohmann::json values = nlohmann::json::object();
    if (!schema.is_array()) return values;
    for (const auto& spec : schema)
        if (spec.contains("name") && spec.contains("default"))
            values[spec["name"].get<std::string>()] = spec["default"];
    return values;
}

const char* stateName(ConnectionState state) {
    switch (state) {
        case ConnectionState::Connecting:
            return "connecting";
        case ConnectionState::Connected:
            return "connected";
        case ConnectionState::Failed:
            return "failed";
        case ConnectionState::Closed:
            return "closed";
    }
    return "?";
}

}  // namespace

PanelActions ControlPanel::draw(const SessionView& view, const ViewerStats& stats,
                                const std::string& sixDofStatus, SixDofSettings& sixDof, float x,
                                float width, float height, const Send& send) {
    PanelActions actions;
    ImGui::SetNextWindowPos(ImVec2(x, 0.0f));
    ImGui::SetNextWindowSize(ImVec2(width, height));
    ImGui::Begin("Obscura", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoTitleBar);
    // Leave room for the labels right of the widgets.
    ImGui::PushItemWidth(-110.0f);
    drawStats(view, stats);
    if (ImGui::Button("Reset (R)")) actions.resetView = true;
    ImGui::SameLine();
    if (ImGui::Button("Screenshot (S)")) actions.screenshot = true;
    ImGui::SameLine();
    if (ImGui::Button("Ortho (P)")) actions.toggleProjection = true;
    if (view.state == ConnectionState::Connected) {
        drawDatasets(view, send);
        drawMethod(view, send);
        drawTransferFunction(view, send);
        drawLight(send);
        drawQuality(view, send);
    }
    drawSixDof(sixDofStatus, sixDof);
    if (!view.errors.empty() && ImGui::CollapsingHeader("Errors", ImGuiTreeNodeFlags_DefaultOpen))
        for (const std::string& error : view.errors) ImGui::TextWrapped("%s", error.c_str());
    ImGui::PopItemWidth();
    ImGui::End();
    return actions;
}

void ControlPanel::drawStats(const SessionView& view, const ViewerStats& stats) {
    ImGui::TextWrapped("%s: %s", stateName(view.state), view.status.c_str());
    if (view.progress)
        ImGui::ProgressBar(static_cast<float>(view.progress->fraction), ImVec2(-1.0f, 0.0f),
                           view.progress->message.c_str());
    const std::uint64_t serverDropped = view.serverStats ? view.serverStats->framesDropped : 0;
    ImGui::Text("%.1f fps   latency %.1f ms (last %.1f)", view.receiveFps, stats.latencyMs,
                stats.lastLatencyMs);
    ImGui::Text("render %.2f ms   encode %.2f ms   decode %.2f ms", stats.renderMs, stats.encodeMs,
                stats.decodeMs);
    ImGui::Text("codec %s   %.2f Mbit/s   keyframes asked %llu", stats.codec.c_str(),
                view.receiveBitsPerSecond / 1e6,
                static_cast<unsigned long long>(view.keyframeRequests));
    ImGui::Text("%.1f KiB/frame   %ux%u %s", stats.bytesPerFrame / 1024.0, stats.width,
                stats.height, (stats.flags & p::FRAME_FINAL) ? "final" : "interactive");
    ImGui::Text("frames %llu shown, dropped %llu here / %llu server",
                static_cast<unsigned long long>(stats.framesShown),
                static_cast<unsigned long long>(view.framesDropped),
                static_cast<unsigned long long>(serverDropped));
    ImGui::Separator();
}

void ControlPanel::drawDatasets(const SessionView& view, const Send& send) {
    const std::string current = view.dataset ? view.dataset->id : "(none)";
    if (ImGui::BeginCombo("dataset", current.c_str())) {
        for (const auto& dataset : view.datasets) {
            const std::string label = dataset.id + "  " + std::to_string(dataset.dims[0]) + "x" +
                                      std::to_string(dataset.dims[1]) + "x" +
                                      std::to_string(dataset.dims[2]) + " " + dataset.modality;
            if (ImGui::Selectable(label.c_str(), dataset.id == current))
                send(p::OpenDataset{0, dataset.id});
        }
        ImGui::EndCombo();
    }
}

bool ControlPanel::drawParameter(const nlohmann::json& spec, nlohmann::json& value) {
    const std::string name = spec.value("name", std::string("?"));
    const std::string type = spec.value("type", std::string());
    bool changed = false;
    if (type == "float" && value.is_number()) {
        float v = value.get<float>();
        changed =
            ImGui::SliderFloat(name.c_str(), &v, spec.value("min", 0.0f), spec.value("max", 1.0f));
        if (changed) value = static_cast<double>(v);
    } else if (type == "int" && value.is_number()) {
        int v = value.get<int>();
        changed = ImGui::SliderInt(name.c_str(), &v, spec.value("min", 0), spec.value("max", 100));
        if (changed) value = v;
    } else if (type == "bool") {
        bool v = value.is_boolean() ? value.get<bool>() : value.get<double>() != 0.0;
        changed = ImGui::Checkbox(name.c_str(), &v);
        if (changed) value = v;
    } else if (type == "color" && value.is_array() && value.size() == 3) {
        float v[3] = {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
        changed = ImGui::ColorEdit3(name.c_str(), v);
        if (changed) value = {v[0], v[1], v[2]};
    } else if (type == "enum" && spec.contains("choices") && value.is_string()) {
        const std::string current = value.get<std::string>();
        if (ImGui::BeginCombo(name.c_str(), current.c_str())) {
            for (const auto& choice : spec["choices"]) {
                const std::string c = choice.get<std::string>();
                if (ImGui::Selectable(c.c_str(), c == current)) {
                    value = c;
                    changed = true;
                }
            }
            ImGui::EndCombo();
        }
    } else {
        // A type newer than this client: shown, not editable.
        ImGui::Text("%s = %s", name.c_str(), value.dump().c_str());
    }
    tooltip(spec);
    return changed;
}

void ControlPanel::drawMethod(const SessionView& view, const Send& send) {
    if (!ImGui::CollapsingHeader("Method", ImGuiTreeNodeFlags_DefaultOpen)) return;
    const nlohmann::json& methods = view.welcome->capabilities.methods;
    const auto methodName = [&](int i) {
        return methods[static_cast<std::size_t>(i)].value("name", std::string("?"));
    };
    const std::string current = mMethod < 0 ? "(server default)" : methodName(mMethod);
    bool changed = false;
    if (ImGui::BeginCombo("method", current.c_str())) {
        for (int i = 0; i < static_cast<int>(methods.size()); ++i) {
            if (ImGui::Selectable(methodName(i).c_str(), i == mMethod)) {
                mMethod = i;
                changed = true;
            }
        }
        ImGui::EndCombo();
    }
    if (mMethod < 0) return;
    const nlohmann::json& method = methods[static_cast<std::size_t>(mMethod)];
    const std::string name = methodName(mMethod);
    const nlohmann::json schema = method.value("parameters", nlohmann::json::array());
    nlohmann::json& values = mParameters.try_emplace(name, defaultParameters(schema)).first->second;
    if (method.contains("description") && method["description"].is_string())
        ImGui::TextWrapped("%s", method["description"].get<std::string>().c_str());
    for (const auto& spec : schema) {
        const std::string parameter = spec.value("name", std::string());
        if (!values.contains(parameter)) continue;
        changed |= drawParameter(spec, values[parameter]);
    }
    if (!changed) return;
    p::SetMethod message;
    message.name = name;
    message.parameters = values;
    // The server applies the same check; refusing here keeps the UI honest.
    if (auto valid = p::validateSetMethod(methods, message); valid)
        send(message);
    else
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", valid.error().message.c_str());
}

// The server's presets (list_presets); until one is picked here the
// server's choice for the dataset (dataset_opened.preset) is shown.
void ControlPanel::drawTransferFunction(const SessionView& view, const Send& send) {
    if (!ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) return;
    if (view.datasetGeneration != mTfGeneration) {
        mTfGeneration = view.datasetGeneration;
        mTfPreset.clear();  // a newly opened dataset gets the server's default
    }
    const std::string current = !mTfPreset.empty() ? mTfPreset
                                : view.datasetPreset.empty()
                                    ? std::string("(server default)")
                                    : view.datasetPreset + " (server default)";
    if (view.presets.empty()) ImGui::TextDisabled("the server offers no presets");
    if (ImGui::BeginCombo("preset", current.c_str())) {
        for (const protocol::TfPreset& preset : view.presets) {
            if (ImGui::Selectable(preset.name.c_str(), preset.name == mTfPreset)) {
                mTfPreset = preset.name;
                send(protocol::SetTransferFunction{0, preset.domain, preset.points});
            }
            if (!preset.description.empty() && ImGui::IsItemHovered())
                ImGui::SetTooltip("%s", preset.description.c_str());
        }
        ImGui::EndCombo();
    }
}

void ControlPanel::drawLight(const Send& send) {
    if (!ImGui::CollapsingHeader("Light")) return;
    bool changed = ImGui::SliderFloat("azimuth", &mLightAzimuth, -180.0f, 180.0f, "%.0f deg");
    changed |= ImGui::SliderFloat("elevation", &mLightElevation, -89.0f, 89.0f, "%.0f deg");
    changed |= ImGui::SliderFloat("intensity", &mLightIntensity, 0.0f, 4.0f);
    changed |= ImGui::Checkbox("fixed in the world (else moves with the camera)", &mLightWorld);
    if (!changed) return;
    const double az = mLightAzimuth * std::numbers::pi / 180.0;
    const double el = mLightElevation * std::numbers::pi / 180.0;
    p::SetLight light;
    light.space = mLightWorld ? p::LightSpace::World : p::LightSpace::Camera;
    // The direction the light travels: from where the angles point, inwards.
    light.direction = {-std::cos(el) * std::sin(az), -std::sin(el), -std::cos(el) * std::cos(az)};
    light.intensity = mLightIntensity;
    send(light);
}

void ControlPanel::drawQuality(const SessionView& view, const Send& send) {
    if (!ImGui::CollapsingHeader("Quality")) return;
    bool changed = false;
    const std::string current(p::toString(mQuality.encoding));
    if (ImGui::BeginCombo("encoding", current.c_str())) {
        for (p::Encoding encoding : view.welcome->capabilities.encodings) {
            // Only what this client decodes too (h264 needs libavcodec's decoder).
            if (usableEncoding(encoding, view.welcome->capabilities.encodings) != encoding)
                continue;
            const std::string name(p::toString(encoding));
            if (ImGui::Selectable(name.c_str(), encoding == mQuality.encoding)) {
                mQuality.encoding = encoding;
                changed = true;
            }
        }
        ImGui::EndCombo();
    }
    int jpegQuality = static_cast<int>(mQuality.jpegQuality);
    if (ImGui::SliderInt("jpeg quality", &jpegQuality, 1, 100)) {
        mQuality.jpegQuality = static_cast<std::uint32_t>(jpegQuality);
        changed = true;
    }
    float scale = static_cast<float>(mQuality.interactiveScale);
    if (ImGui::SliderFloat("interactive scale", &scale, 0.05f, 1.0f)) {
        mQuality.interactiveScale = scale;
        changed = true;
    }
    float still = static_cast<float>(mQuality.stillQuality);
    if (ImGui::SliderFloat("still quality", &still, 0.25f, 8.0f)) {
        mQuality.stillQuality = still;
        changed = true;
    }
    int passes = static_cast<int>(mQuality.stillPasses);
    if (ImGui::SliderInt("still passes", &passes, 1,
                         static_cast<int>(protocol::MAX_STILL_PASSES))) {
        mQuality.stillPasses = static_cast<std::uint32_t>(passes);
        changed = true;
    }
    if (changed) send(mQuality);
}

void ControlPanel::drawSixDof(const std::string& status, SixDofSettings& settings) {
    if (!ImGui::CollapsingHeader("3D mouse")) return;
    ImGui::TextWrapped("%s", status.c_str());
    float sensitivity = static_cast<float>(settings.sensitivity);
    if (ImGui::SliderFloat("sensitivity", &sensitivity, 0.05f, 5.0f, "%.2f",
                           ImGuiSliderFlags_Logarithmic))
        settings.sensitivity = sensitivity;
    ImGui::SliderInt("dead zone", &settings.deadZone, 0, 120);
    static const char* CHANNELS[] = {"invert azimuth", "invert elevation", "invert pan right",
                                     "invert pan up", "invert zoom"};
    for (std::size_t i = 0; i < CAMERA_CHANNELS; ++i)
        ImGui::Checkbox(CHANNELS[i], &settings.bindings[i].inverted);
}

}  // namespace obscura::native
