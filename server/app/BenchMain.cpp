// obscura-bench: frame times of a method while the camera turns 1 degree per
// frame. Also measures the same frames without empty-space skipping and
// prints the ratio, both measured in this run.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "GlSession.h"
#include "SceneOptions.h"
#include "obscura/render/Renderer.h"

namespace {

struct Stats {
    double median = 0, min = 0, max = 0, gpuMedian = 0;
};

double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Renders warmup + frames frames; the camera orbits 1 degree per frame.
obscura::Result<Stats> run(obscura::Renderer& renderer, obscura::Scene scene, int frames,
                           int warmup) {
    std::vector<double> wall, gpu;
    const glm::vec3 eye0 = scene.camera.eye;
    for (int i = 0; i < warmup + frames; ++i) {
        const float angle = glm::radians(static_cast<float>(i));
        const glm::vec3 offset = eye0 - scene.camera.target;
        const glm::vec3 rotated(offset.x * std::cos(angle) + offset.z * std::sin(angle), offset.y,
                                -offset.x * std::sin(angle) + offset.z * std::cos(angle));
        scene.camera.eye = scene.camera.target + rotated;
        scene.settings.frameIndex = static_cast<std::uint32_t>(i);
        auto frame = renderer.render(scene);
        if (!frame) return frame.error();
        if (i >= warmup) {
            wall.push_back(frame->wallMs);
            gpu.push_back(frame->gpuMs);
        }
    }
    Stats s;
    s.median = medianOf(wall);
    s.min = *std::min_element(wall.begin(), wall.end());
    s.max = *std::max_element(wall.begin(), wall.end());
    s.gpuMedian = medianOf(gpu);
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-bench: frame times while the camera turns 1 degree per frame"};
    SceneOptions options;
    options.step = 1.0f;
    options.addTo(app);
    int frames = 20;
    int warmup = 3;
    bool compare = true;
    app.add_option("--frames", frames, "Measured frames")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    app.add_option("--warmup", warmup, "Frames before measuring")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    app.add_flag("!--no-compare", compare, "Skip the run without empty-space skipping");
    CLI11_PARSE(app, argc, argv);

    auto scene = buildScene(options);
    if (!scene) {
        std::fprintf(stderr, "obscura-bench: %s\n", scene.message().c_str());
        return 2;
    }
    auto context = openGlSession(options.device);
    if (!context) {
        std::fprintf(stderr, "obscura-bench: %s\n", context.message().c_str());
        return 3;
    }
    Renderer renderer;
    const glm::ivec3 d = scene->volume->dims;
    std::printf("volume %dx%dx%d %s, %dx%d, step %.2f, method %s, tf %s\n", d.x, d.y, d.z,
                scalarTypeName(scene->volume->type), scene->viewport.x, scene->viewport.y,
                static_cast<double>(scene->settings.stepVoxels), scene->method.c_str(),
                scene->transferFunction.name().c_str());

    const bool skipping = scene->settings.emptySpaceSkipping;
    Stats withoutSkipping;
    if (compare && skipping) {
        Scene off = *scene;
        off.settings.emptySpaceSkipping = false;
        auto s = run(renderer, off, frames, warmup);
        if (!s) {
            std::fprintf(stderr, "obscura-bench: %s\n", s.message().c_str());
            return 4;
        }
        withoutSkipping = *s;
        std::printf("skipping=off median_ms=%.2f min_ms=%.2f max_ms=%.2f gpu_median_ms=%.2f\n",
                    s->median, s->min, s->max, s->gpuMedian);
    }
    auto stats = run(renderer, *scene, frames, warmup);
    if (!stats) {
        std::fprintf(stderr, "obscura-bench: %s\n", stats.message().c_str());
        return 4;
    }
    std::printf("skipping=%s median_ms=%.2f min_ms=%.2f max_ms=%.2f gpu_median_ms=%.2f\n",
                skipping ? "on" : "off", stats->median, stats->min, stats->max, stats->gpuMedian);
    if (compare && skipping)
        std::printf("empty-space skipping speed-up: %.2fx (off/on median, same run)\n",
                    withoutSkipping.median / stats->median);
    std::printf("obscura method=%s frames=%d median_ms=%.2f min_ms=%.2f max_ms=%.2f\n",
                scene->method.c_str(), frames, stats->median, stats->min, stats->max);
    return 0;
}
