#include "GlTestSupport.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "obscura/volume/DemoVolumes.h"

namespace obscura::test {

namespace {
std::unique_ptr<Renderer> gRenderer;
}

Renderer& sharedRenderer() {
    if (!gRenderer) gRenderer = std::make_unique<Renderer>();
    return *gRenderer;
}

void releaseSharedRenderer() {
    gRenderer.reset();
}

Scene makeScene(std::shared_ptr<const Volume> volume, const std::string& preset,
                const std::string& method, int size) {
    Scene scene;
    scene.volumeId = volumeFingerprint(*volume);
    scene.volume = std::move(volume);
    auto tf = TransferFunction::load(preset, scene.volume->valueRange());
    if (tf) scene.transferFunction = std::move(*tf);
    scene.camera = Camera::orbit(30.0f, 20.0f, 2.6f, scene.boundingRadius());
    scene.viewport = {size, size};
    scene.method = method;
    scene.settings.stepVoxels = 0.5f;
    scene.settings.frameIndex = 7;
    return scene;
}

Scene topDownScene(std::shared_ptr<const Volume> volume, const std::string& method,
                   TransferFunction tf, int size) {
    Scene scene = makeScene(std::move(volume), "generic", method, size);
    scene.transferFunction = std::move(tf);
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = static_cast<float>(size);
    scene.settings.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return scene;
}

int countForeground(const Frame& frame, glm::vec3 background) {
    int count = 0;
    const glm::ivec3 bg = glm::ivec3(glm::round(background * 255.0f));
    for (std::size_t i = 0; i + 3 < frame.rgba.size(); i += 4)
        if (std::abs(frame.rgba[i] - bg.r) > 2 || std::abs(frame.rgba[i + 1] - bg.g) > 2 ||
            std::abs(frame.rgba[i + 2] - bg.b) > 2)
            ++count;
    return count;
}

std::shared_ptr<const Volume> volumeFrom(glm::ivec3 dims,
                                         const std::function<double(int, int, int)>& value,
                                         const std::string& name) {
    Volume v(dims, ScalarType::UInt8);
    v.modality = "synthetic";
    v.name = name;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) v.setValue(x, y, z, value(x, y, z));
    v.invalidateCache();
    return std::make_shared<const Volume>(std::move(v));
}

std::shared_ptr<const Volume> shapeVolume(glm::ivec3 dims,
                                          const std::function<bool(int, int, int)>& inside,
                                          const std::string& name) {
    return volumeFrom(
        dims, [&](int x, int y, int z) { return inside(x, y, z) ? 255.0 : 0.0; }, name);
}

Volume sheppLoganInt16(int size) {
    const Volume v = makeSheppLoganPhantom(size);
    Volume wide(v.dims, ScalarType::Int16);
    wide.spacing = v.spacing;
    wide.modality = "synthetic";
    for (int z = 0; z < v.dims.z; ++z)
        for (int y = 0; y < v.dims.y; ++y)
            for (int x = 0; x < v.dims.x; ++x)
                wide.setValue(x, y, z, v.valueAt(x, y, z) * 8.0 - 1000.0);
    return wide;
}

TransferFunction stepTf(float tau, glm::vec3 colour) {
    return *TransferFunction::fromPoints({{0.0, glm::vec4(colour, 0.0f)},
                                          {0.4999, glm::vec4(colour, 0.0f)},
                                          {0.5001, glm::vec4(colour, tau)},
                                          {1.0, glm::vec4(colour, tau)}});
}

void setParameter(Scene& scene, const std::string& assignment) {
    const RenderMethod* method = sharedRenderer().findMethod(scene.method);
    ASSERT_NE(method, nullptr);
    ASSERT_TRUE(scene.parameters.setFromString(method->parameters(), assignment)) << assignment;
}

double meanRedOverColumns(const Frame& frame, int x0, int x1, double widthMm, int marginRows) {
    double sum = 0.0;
    int count = 0;
    for (int py = marginRows; py < frame.height - marginRows; ++py)
        for (int px = 0; px < frame.width; ++px) {
            const double xmm = (px + 0.5) / frame.width * widthMm;
            if (xmm < x0 || xmm > x1 + 1) continue;
            sum += frame.rgba[static_cast<std::size_t>((py * frame.width + px) * 4)];
            ++count;
        }
    return sum / count;
}

Frame renderOk(const Scene& scene) {
    auto frame = sharedRenderer().render(scene);
    EXPECT_TRUE(frame) << frame.message();
    return frame ? std::move(*frame) : Frame{};
}

double statOf(const Frame& frame, const std::string& name) {
    const auto it = frame.stats.find(name);
    return it == frame.stats.end() ? -1.0 : it->second;
}

}  // namespace obscura::test
