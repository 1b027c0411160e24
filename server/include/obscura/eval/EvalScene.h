#pragma once
// An evaluation scene: a JSON file under tests/scenes/ naming a dataset, TF,
// camera, light, viewport, method parameters, quality settings, the
// reference to compare against and an optional sweep for stability.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "obscura/render/Scene.h"
#include "obscura/util/Result.h"

namespace obscura {

struct QualitySetting {
    std::string name = "default";
    float stepVoxels = 0.5f;
};

struct ReferenceSpec {
    std::string method = "emission-absorption";
    nlohmann::json parameters = nlohmann::json::object();
    // A reference is rendered until it is finished: every pixel has the
    // method's full sample count ("converged") and, for a progressive method,
    // a standard error. At least `frames` frames, at most `maxFrames` (a
    // bound on time; a reference not finished by then fails the scene).
    int frames = 1;
    int maxFrames = 100000;
    float stepVoxels = 0.125f;
};

enum class SweepKind { None, CameraAzimuth, LightAzimuth };

struct SweepSpec {
    SweepKind kind = SweepKind::None;
    float from = 0.0f;  // degrees
    float to = 0.0f;
    int frames = 0;
};

struct EvalScene {
    std::string name;
    std::string description;
    std::filesystem::path file;
    Scene scene;  // volume loaded, TF, camera, light, viewport, settings
    // The keys of the scene's "methods": a method's name, or "name@label"
    // for a variant of it with parameters of its own (variants share the
    // scene's reference, rendered once). Results carry the key.
    std::vector<std::string> methods;
    std::map<std::string, nlohmann::json> methodParameters;  // per-key overrides
    std::vector<QualitySetting> settings;
    ReferenceSpec reference;
    SweepSpec sweep;
};

// The render method a "methods" key names: the part before any '@'.
std::string methodOfKey(const std::string& key);

// Loads the scene and its volume. Dataset paths that are not "demo:" names
// are resolved against `dataDir` (then against the scene file's folder).
Result<EvalScene> loadEvalScene(const std::filesystem::path& file,
                                const std::filesystem::path& dataDir);

// Applies a sweep step (0..frames-1) to a copy of the scene.
Scene sweepScene(const EvalScene& scene, int step);

}  // namespace obscura
