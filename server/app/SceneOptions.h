#pragma once
// Command-line options shared by obscura-render and obscura-bench, and how
// they become a Scene.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "obscura/render/BackgroundTasks.h"
#include "obscura/render/Scene.h"
#include "obscura/util/Result.h"

namespace obscura {

struct SceneOptions {
    std::string volume;
    std::string labels;  // label volume for structure selection (vom structure=ID)
    std::string transferFunction = "auto";
    std::string method = "phong";
    std::vector<std::string> parameters;
    std::string camera = "orbit:30,20,2.6";
    std::string size = "512x512";
    float step = 0.5f;
    bool noJitter = false;
    bool noSkipping = false;
    bool noEarlyTermination = false;
    std::string clipBox;    // x0,y0,z0,x1,y1,z1 in [0,1]
    std::string clipPlane;  // a,b,c,d in normalised volume coordinates
    std::string light = "headlight";
    float lightIntensity = 1.0f;
    std::string background = "0,0,0";
    std::string device;
    std::vector<std::string> meshes;  // SOURCE[@TRANSFORM] (docs/meshes.md)

    void addTo(CLI::App& app);
};

// Loads a file or builds "demo:NAME" volumes.
Result<Volume> loadSceneVolume(const std::string& spec);

// Parses "WxH".
Result<glm::ivec2> parseSize(const std::string& text);

// Builds the scene; the volume is loaded from options.volume.
Result<Scene> buildScene(const SceneOptions& options);

// --frame-timeout-ms for the offline tools (obscura-render, obscura-eval).
void addFrameTimeoutOption(CLI::App& app, int& frameTimeoutMs);

// --lhist-cache for the offline tools; then the services it configures:
// synchronous preprocessing with progress on stderr, cached in that
// directory ('none': memory only).
void addLhistCacheOption(CLI::App& app, std::string& directory);
std::shared_ptr<BackgroundServices> offlineBackgroundServices(const std::string& lhistCache);

}  // namespace obscura
