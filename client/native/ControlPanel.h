#pragma once
// The parameter UI (Dear ImGui): connection and stats, dataset picker,
// method selector with controls generated from the method schemas in
// welcome, TF preset, light direction, quality/encoding and the 6-DoF
// settings. It turns edits into complete-state protocol messages.
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "RemoteSession.h"
#include "SixDofMapping.h"
#include "ViewerStats.h"

namespace obscura::native {

struct PanelActions {
    bool resetView = false;
    bool screenshot = false;
    bool toggleProjection = false;
};

class ControlPanel {
  public:
    using Send = std::function<void(protocol::ClientMessage)>;
    explicit ControlPanel(protocol::SetQuality quality) : mQuality(quality) {}

    // Draws the panel at the window's right edge, `width` pixels wide.
    PanelActions draw(const SessionView& view, const ViewerStats& stats,
                      const std::string& sixDofStatus, SixDofSettings& sixDof, float x, float width,
                      float height, const Send& send);

    const protocol::SetQuality& quality() const { return mQuality; }
    // The startup fallback (StreamDecoder.h usableEncoding).
    void setEncoding(protocol::Encoding encoding) { mQuality.encoding = encoding; }

  private:
    void drawStats(const SessionView& view, const ViewerStats& stats);
    void drawDatasets(const SessionView& view, const Send& send);
    void drawMethod(const SessionView& view, const Send& send);
    bool drawParameter(const nlohmann::json& spec, nlohmann::json& value);
    void drawTransferFunction(const SessionView& view, const Send& send);
    void drawLight(const Send& send);
    void drawQuality(const SessionView& view, const Send& send);
    void drawSixDof(const std::string& status, SixDofSettings& settings);

    protocol::SetQuality mQuality;
    int mMethod = -1;                                   // -1: the server's default
    std::map<std::string, nlohmann::json> mParameters;  // per method, complete
    std::string mTfPreset;                              // empty: the server's default
    std::uint32_t mTfGeneration = 0;                    // dataset mTfPreset applies to
    float mLightAzimuth = 0.0f;                         // degrees; 0/0 = a headlight
    float mLightElevation = 0.0f;
    float mLightIntensity = 1.0f;
    bool mLightWorld = false;
};

}  // namespace obscura::native
