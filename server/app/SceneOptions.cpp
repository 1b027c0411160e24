#include "SceneOptions.h"

#include <cmath>
#include <sstream>

#include "obscura/render/MeshSource.h"
#include "obscura/render/RenderMethod.h"
#include "obscura/render/TfPresetLibrary.h"
#include "obscura/volume/DemoVolumes.h"
#include "obscura/volume/LabelVolume.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

Result<std::vector<float>> parseFloats(const std::string& text, std::size_t count,
                                       const std::string& what) {
    std::vector<float> values;
    std::stringstream in(text);
    std::string token;
    while (std::getline(in, token, ',')) {
        char* end = nullptr;
        const float v = std::strtof(token.c_str(), &end);
        if (token.empty() || end != token.c_str() + token.size() || !std::isfinite(v))
            return makeError(what + ": '" + token + "' is not a finite number");
        values.push_back(v);
    }
    if (values.size() != count)
        return makeError(what + ": expected " + std::to_string(count) + " comma-separated numbers");
    return values;
}

Result<Light> parseLight(const std::string& text) {
    Light light;
    if (text == "headlight") return light;
    const auto colon = text.find(':');
    const std::string kind = text.substr(0, colon);
    if (colon == std::string::npos || (kind != "dir" && kind != "point"))
        return makeError("--light: expected headlight, dir:X,Y,Z or point:X,Y,Z");
    auto v = parseFloats(text.substr(colon + 1), 3, "--light");
    if (!v) return v.error();
    const glm::vec3 xyz((*v)[0], (*v)[1], (*v)[2]);
    if (kind == "dir") {
        light.type = LightType::Directional;
        light.direction = xyz;
    } else {
        light.type = LightType::Point;
        light.position = xyz;
    }
    return light;
}

}  // namespace

void SceneOptions::addTo(CLI::App& app) {
    app.add_option("--volume", volume,
                   "Volume file, DICOM directory, or "
                   "demo:chest-ct|demo:phantom|demo:cornell|demo:cornell-hard "
                   "(optionally :SIZE)")
        ->required();
    app.add_option("--labels", labels,
                   "Label volume (uint8/uint16 structure ids, the volume's dims; any volume "
                   "format, or demo:phantom-labels[:SIZE]) for vom's structure=ID");
    app.add_option("--tf", transferFunction,
                   "Transfer function preset (ct-skin-bone, ct-bone, ct-soft-tissue, ct-lung, "
                   "mri-brain, generic, grey-ramp, cornell), a JSON file, or auto")
        ->capture_default_str();
    app.add_option("--method", method, "Render method (emission-absorption, phong)")
        ->capture_default_str();
    app.add_option("--param", parameters, "Method parameter NAME=VALUE (repeatable)");
    app.add_option("--camera", camera,
                   "orbit:AZ,EL,DIST[,ortho] or lookat:EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ[,FOV]]")
        ->capture_default_str();
    app.add_option("--size", size, "Image size WxH")->capture_default_str();
    app.add_option("--step", step, "Sample step in voxels")->capture_default_str();
    app.add_flag("--no-jitter", noJitter, "Start every ray at the same offset");
    app.add_flag("--no-skipping", noSkipping, "Disable empty-space skipping");
    app.add_flag("--no-early-termination", noEarlyTermination, "March every ray to the end");
    app.add_option("--clip-box", clipBox, "Clip box x0,y0,z0,x1,y1,z1 in [0,1]");
    app.add_option("--clip-plane", clipPlane,
                   "Clip plane a,b,c,d: keeps a*x+b*y+c*z+d >= 0 in [0,1]^3 volume coordinates");
    app.add_option("--mesh", meshes,
                   "Mesh FILE.stl|FILE.obj|demo:implant|demo:plate[@tx,ty,tz,scale or 16 numbers "
                   "row-major] into the volume's local frame (mm, origin at its centre; "
                   "repeatable; vao and vct draw meshes)");
    app.add_option("--light", light, "headlight, dir:X,Y,Z (travel direction) or point:X,Y,Z (mm)")
        ->capture_default_str();
    app.add_option("--light-intensity", lightIntensity, "Light intensity")->capture_default_str();
    app.add_option("--background", background, "Background colour r,g,b in [0,1]")
        ->capture_default_str();
    app.add_option("--device", device,
                   "EGL device: auto, surfaceless or a device number (env OBSCURA_EGL_DEVICE)");
}

Result<Volume> loadSceneVolume(const std::string& spec) {
    if (spec.starts_with("demo:")) return makeDemoVolume(spec);
    return loadVolume(spec);
}

Result<glm::ivec2> parseSize(const std::string& text) {
    const auto x = text.find('x');
    if (x == std::string::npos) return makeError("--size: expected WxH, got '" + text + "'");
    char* end = nullptr;
    const long w = std::strtol(text.c_str(), &end, 10);
    if (end != text.c_str() + x) return makeError("--size: bad width in '" + text + "'");
    const std::string rest = text.substr(x + 1);
    const long h = std::strtol(rest.c_str(), &end, 10);
    if (rest.empty() || end != rest.c_str() + rest.size())
        return makeError("--size: bad height in '" + text + "'");
    if (w < 1 || h < 1 || w > 8192 || h > 8192)
        return makeError("--size: " + text + " outside 1x1..8192x8192");
    return glm::ivec2(static_cast<int>(w), static_cast<int>(h));
}

Result<Scene> buildScene(const SceneOptions& options) {
    auto volume = loadSceneVolume(options.volume);
    if (!volume) return volume.error();
    Scene scene;
    scene.volumeId = volumeFingerprint(*volume);
    auto shared = std::make_shared<const Volume>(std::move(*volume));
    scene.volume = shared;
    if (!options.labels.empty()) {
        auto labels = loadLabelVolume(options.labels, *shared);
        if (!labels) return labels.error();
        scene.labelsId = volumeFingerprint(**labels);
        scene.labels = std::move(*labels);
    }

    const std::string preset =
        options.transferFunction == "auto" ? defaultPresetFor(*shared) : options.transferFunction;
    auto tf = TransferFunction::load(preset, shared->valueRange());
    if (!tf) return tf.error();
    scene.transferFunction = std::move(*tf);

    auto camera = Camera::parse(options.camera, scene.boundingRadius());
    if (!camera) return camera.error();
    scene.camera = *camera;

    auto size = parseSize(options.size);
    if (!size) return size.error();
    scene.viewport = *size;

    auto light = parseLight(options.light);
    if (!light) return light.error();
    scene.light = *light;
    scene.light.intensity = options.lightIntensity;

    RenderSettings& s = scene.settings;
    s.stepVoxels = options.step;
    s.jitter = !options.noJitter;
    s.emptySpaceSkipping = !options.noSkipping;
    s.earlyTermination = !options.noEarlyTermination;
    if (!options.clipBox.empty()) {
        auto box = parseFloats(options.clipBox, 6, "--clip-box");
        if (!box) return box.error();
        s.clipMin = {(*box)[0], (*box)[1], (*box)[2]};
        s.clipMax = {(*box)[3], (*box)[4], (*box)[5]};
    }
    if (!options.clipPlane.empty()) {
        auto plane = parseFloats(options.clipPlane, 4, "--clip-plane");
        if (!plane) return plane.error();
        s.clipPlane = {(*plane)[0], (*plane)[1], (*plane)[2], (*plane)[3]};
    }
    auto bg = parseFloats(options.background, 3, "--background");
    if (!bg) return bg.error();
    s.background = {(*bg)[0], (*bg)[1], (*bg)[2], 1.0f};
    if (Status st = s.validate(); !st) return st.error();

    scene.method = options.method;
    // Parameters are checked against the method's schema by the renderer,
    // but parse them here so a typo fails before any GL work.
    const auto methods = createBuiltinMethods();
    const RenderMethod* method = nullptr;
    std::string names;
    for (const auto& m : methods) {
        if (m->name() == options.method) method = m.get();
        names += (names.empty() ? "" : ", ") + std::string(m->name());
    }
    if (method == nullptr)
        return makeError("--method: unknown method '" + options.method + "' (" + names + ")");
    for (const std::string& assignment : options.parameters)
        if (Status st = scene.parameters.setFromString(method->parameters(), assignment); !st)
            return makeError("--param: " + st.message());
    for (const std::string& spec : options.meshes) {
        const std::size_t at = spec.rfind('@');
        auto transform = parseMeshTransform(at == std::string::npos ? "" : spec.substr(at + 1));
        if (!transform) return makeError("--mesh " + spec + ": " + transform.message());
        auto instance = loadMeshInstance(spec.substr(0, at), *transform);
        if (!instance) return makeError("--mesh " + spec + ": " + instance.message());
        scene.meshes.push_back(std::move(*instance));
    }
    if (Status st = validateSceneMeshes(scene.meshes); !st)
        return makeError("--mesh: " + st.message());
    return scene;
}

void addFrameTimeoutOption(CLI::App& app, int& frameTimeoutMs) {
    app.add_option("--frame-timeout-ms", frameTimeoutMs,
                   "How long to wait for the GPU to finish one frame before failing it (a "
                   "CPU rasteriser shared with other jobs can need more than the default)")
        ->capture_default_str()
        ->check(CLI::Range(1, 3600000));
}

void addLhistCacheOption(CLI::App& app, std::string& directory) {
    directory = defaultServiceCacheDirectory("lhist").string();
    app.add_option("--lhist-cache", directory,
                   "Directory caching the lhist method's preprocessing ('none': do not cache)")
        ->capture_default_str();
}

std::shared_ptr<BackgroundServices> offlineBackgroundServices(const std::string& lhistCache) {
    BackgroundServiceOptions options;
    options.logProgress = true;
    options.cacheDirectories["lhist"] =
        lhistCache == "none" ? std::filesystem::path() : std::filesystem::path(lhistCache);
    return BackgroundServices::create(options);
}

}  // namespace obscura
