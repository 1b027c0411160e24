#include "obscura/eval/EvalScene.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "obscura/render/MeshSource.h"
#include "obscura/volume/DemoVolumes.h"
#include "obscura/volume/LabelVolume.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

Result<glm::vec3> readVec3(const nlohmann::json& j, const std::string& field) {
    if (!j.is_array() || j.size() != 3)
        return makeError("\"" + field + "\" must be an array of 3 numbers");
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!j[static_cast<std::size_t>(i)].is_number())
            return makeError("\"" + field + "\" must be an array of 3 numbers");
        v[i] = j[static_cast<std::size_t>(i)].get<float>();
    }
    return v;
}

Result<Light> readLight(const nlohmann::json& j) {
    Light light;
    if (j.is_string() && j.get<std::string>() == "headlight") return light;
    if (!j.is_object()) return makeError("\"light\" must be \"headlight\" or an object");
    const std::string type = j.value("type", "directional");
    if (type == "directional") {
        light.type = LightType::Directional;
        auto d =
            readVec3(j.value("direction", nlohmann::json::array({0, 0, -1})), "light.direction");
        if (!d) return d.error();
        light.direction = *d;
    } else if (type == "point") {
        light.type = LightType::Point;
        auto p = readVec3(j.value("position", nlohmann::json::array({0, 0, 0})), "light.position");
        if (!p) return p.error();
        light.position = *p;
    } else if (type != "headlight") {
        return makeError("light.type must be headlight, directional or point");
    }
    if (j.contains("color")) {
        auto c = readVec3(j["color"], "light.color");
        if (!c) return c.error();
        light.color = *c;
    }
    light.intensity = j.value("intensity", 1.0f);
    if (Status s = light.validate(); !s) return s.error();
    return light;
}

Result<Volume> loadDataset(const std::string& dataset, const std::filesystem::path& dataDir,
                           const std::filesystem::path& sceneDir) {
    if (dataset.starts_with("demo:")) return makeDemoVolume(dataset);
    std::filesystem::path path = dataDir / dataset;
    if (!std::filesystem::exists(path)) path = sceneDir / dataset;
    return loadVolume(path);
}

// "meshes": [{"source": "demo:implant" | FILE (data dir, then the scene's
// dir), "transform": "tx,ty,tz,scale" | 16 numbers row-major, "color":
// [r, g, b], "opacity": a}] (docs/meshes.md).
Result<std::vector<MeshInstance>> readMeshes(const nlohmann::json& list,
                                             const std::filesystem::path& dataDir,
                                             const std::filesystem::path& sceneDir) {
    if (!list.is_array()) return makeError("\"meshes\" must be an array");
    std::vector<MeshInstance> meshes;
    for (const nlohmann::json& m : list) {
        if (!m.is_object() || !m.contains("source") || !m["source"].is_string())
            return makeError("a mesh needs a \"source\"");
        std::string source = m["source"].get<std::string>();
        if (!source.starts_with("demo:") && !std::filesystem::exists(dataDir / source))
            source = (sceneDir / source).string();
        else if (!source.starts_with("demo:"))
            source = (dataDir / source).string();
        Result<glm::mat4> transform = glm::mat4(1.0f);
        if (m.contains("transform")) {
            const auto& t = m["transform"];
            std::string text;
            if (t.is_string()) text = t.get<std::string>();
            if (t.is_array())
                for (const auto& x : t) {
                    if (!x.is_number()) return makeError("mesh transform: numbers only");
                    text += (text.empty() ? "" : ",") + std::to_string(x.get<double>());
                }
            transform = parseMeshTransform(text);
            if (!transform) return transform.error();
        }
        auto instance = loadMeshInstance(source, *transform);
        if (!instance) return instance.error();
        if (m.contains("color")) {
            auto colour = readVec3(m["color"], "mesh color");
            if (!colour) return colour.error();
            instance->colour = *colour;
        }
        instance->opacity = m.value("opacity", 1.0f);
        meshes.push_back(std::move(*instance));
    }
    if (Status s = validateSceneMeshes(meshes); !s) return s.error();
    return meshes;
}

}  // namespace

Result<EvalScene> loadEvalScene(const std::filesystem::path& file,
                                const std::filesystem::path& dataDir) {
    const std::string where = file.string() + ": ";
    std::ifstream in(file);
    if (!in) return makeError(where + "cannot read the scene file");
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object()) return makeError(where + "not a JSON object");
    if (!j.contains("dataset") || !j["dataset"].is_string())
        return makeError(where + "missing \"dataset\"");

    EvalScene es;
    es.file = file;
    es.name = j.value("name", file.stem().string());
    es.description = j.value("description", std::string());

    auto volume = loadDataset(j["dataset"].get<std::string>(), dataDir, file.parent_path());
    if (!volume) return makeError(where + volume.message());
    if (j.contains("spacing")) {
        auto spacing = readVec3(j["spacing"], "spacing");
        if (!spacing) return makeError(where + spacing.message());
        volume->spacing = glm::dvec3(*spacing);
    }
    Scene& scene = es.scene;
    scene.volumeId = volumeFingerprint(*volume) ^ std::hash<std::string>{}(es.name);
    scene.volume = std::make_shared<const Volume>(std::move(*volume));
    if (j.contains("labels")) {
        if (!j["labels"].is_string()) return makeError(where + "labels must be a dataset name");
        auto labels = loadDataset(j["labels"].get<std::string>(), dataDir, file.parent_path());
        if (!labels) return makeError(where + "labels: " + labels.message());
        if (Status s = checkLabelVolume(*labels, *scene.volume); !s)
            return makeError(where + s.error().message);
        scene.labelsId = volumeFingerprint(*labels);
        scene.labels = std::make_shared<const Volume>(std::move(*labels));
    }

    if (j.contains("meshes")) {
        auto meshes = readMeshes(j["meshes"], dataDir, file.parent_path());
        if (!meshes) return makeError(where + meshes.message());
        scene.meshes = std::move(*meshes);
    }

    const nlohmann::json tfJson = j.value("tf", nlohmann::json("generic"));
    auto tf = tfJson.is_string()
                  ? TransferFunction::load(tfJson.get<std::string>(), scene.volume->valueRange())
                  : TransferFunction::fromJson(tfJson, scene.volume->valueRange());
    if (!tf) return makeError(where + tf.message());
    scene.transferFunction = std::move(*tf);

    auto camera =
        Camera::parse(j.value("camera", std::string("orbit:30,20,2.6")), scene.boundingRadius());
    if (!camera) return makeError(where + camera.message());
    scene.camera = *camera;
    if (j.contains("light")) {
        auto light = readLight(j["light"]);
        if (!light) return makeError(where + light.message());
        scene.light = *light;
    }
    if (j.contains("viewport")) {
        const auto& v = j["viewport"];
        if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() ||
            !v[1].is_number_integer())
            return makeError(where + "\"viewport\" must be [width, height]");
        scene.viewport = {v[0].get<int>(), v[1].get<int>()};
    } else {
        scene.viewport = {128, 128};
    }
    scene.settings.stepVoxels = j.value("step", 0.5f);
    scene.settings.frameIndex = 1;
    if (j.contains("clipBox")) {
        const auto& c = j["clipBox"];
        if (!c.is_array() || c.size() != 6) return makeError(where + "\"clipBox\" needs 6 numbers");
        scene.settings.clipMin = {c[0].get<float>(), c[1].get<float>(), c[2].get<float>()};
        scene.settings.clipMax = {c[3].get<float>(), c[4].get<float>(), c[5].get<float>()};
    }
    if (j.contains("clipPlane")) {
        const auto& c = j["clipPlane"];
        if (!c.is_array() || c.size() != 4)
            return makeError(where + "\"clipPlane\" needs 4 numbers");
        scene.settings.clipPlane = {c[0].get<float>(), c[1].get<float>(), c[2].get<float>(),
                                    c[3].get<float>()};
    }
    if (Status s = scene.settings.validate(); !s) return makeError(where + s.message());

    if (j.contains("methods")) {
        if (!j["methods"].is_object())
            return makeError(where + "\"methods\" must map method names to parameter objects");
        for (const auto& [key, params] : j["methods"].items()) {
            if (methodOfKey(key).empty())
                return makeError(where + "method key \"" + key + "\" names no method");
            es.methods.push_back(key);
            es.methodParameters[key] = params;
        }
    }
    if (j.contains("settings")) {
        for (const auto& s : j["settings"]) {
            QualitySetting q;
            q.name = s.value("name", std::string("default"));
            q.stepVoxels = s.value("step", 0.5f);
            es.settings.push_back(q);
        }
    } else {
        es.settings = {{"fast", 1.0f}, {"default", 0.5f}};
    }
    if (j.contains("reference")) {
        const auto& r = j["reference"];
        es.reference.method = r.value("method", es.reference.method);
        es.reference.parameters = r.value("parameters", nlohmann::json::object());
        es.reference.frames = std::max(1, r.value("frames", 1));
        es.reference.maxFrames =
            std::clamp(r.value("maxFrames", es.reference.maxFrames), 1, 10000000);
        if (es.reference.frames > es.reference.maxFrames)
            return makeError(where + "reference.frames exceeds reference.maxFrames");
        es.reference.stepVoxels = r.value("step", es.reference.stepVoxels);
    }
    if (j.contains("sweep")) {
        const auto& s = j["sweep"];
        const std::string kind = s.value("kind", std::string());
        if (kind == "camera-azimuth")
            es.sweep.kind = SweepKind::CameraAzimuth;
        else if (kind == "light-azimuth")
            es.sweep.kind = SweepKind::LightAzimuth;
        else
            return makeError(where + "sweep.kind must be camera-azimuth or light-azimuth");
        es.sweep.from = s.value("from", 0.0f);
        es.sweep.to = s.value("to", 10.0f);
        es.sweep.frames = std::clamp(s.value("frames", 5), 2, 360);
    }
    return es;
}

std::string methodOfKey(const std::string& key) {
    return key.substr(0, key.find('@'));
}

Scene sweepScene(const EvalScene& es, int step) {
    Scene scene = es.scene;
    if (es.sweep.kind == SweepKind::None || es.sweep.frames < 2) return scene;
    const float t = static_cast<float>(step) / static_cast<float>(es.sweep.frames - 1);
    const float angle = glm::radians(es.sweep.from + t * (es.sweep.to - es.sweep.from));
    auto rotateY = [angle](glm::vec3 v) {
        return glm::vec3(v.x * std::cos(angle) + v.z * std::sin(angle), v.y,
                         -v.x * std::sin(angle) + v.z * std::cos(angle));
    };
    if (es.sweep.kind == SweepKind::CameraAzimuth) {
        scene.camera.eye = scene.camera.target + rotateY(scene.camera.eye - scene.camera.target);
    } else {
        if (scene.light.type == LightType::Headlight) {
            scene.light.type = LightType::Directional;
            scene.light.direction = scene.camera.forward();
        }
        scene.light.direction = rotateY(scene.light.direction);
        scene.light.position = rotateY(scene.light.position);
    }
    return scene;
}

}  // namespace obscura
