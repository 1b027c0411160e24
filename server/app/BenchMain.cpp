// obscura-bench: frame times of a method while the camera turns 1 degree per
// frame. Also measures the same frames without empty-space skipping and
// prints the ratio, both measured in this run. --baseline METHOD renders
// each frame with that method too, interleaved, and prints the overhead
// ratio (e.g. dsat3d against phong, diaz2010's "frame time overhead"), the
// structures' build times against the volume's load time, and each
// structure's GPU memory.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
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

glm::vec3 orbitEye(const obscura::Scene& scene, glm::vec3 eye0, int frame) {
    const float angle = glm::radians(static_cast<float>(frame));
    const glm::vec3 offset = eye0 - scene.camera.target;
    return scene.camera.target +
           glm::vec3(offset.x * std::cos(angle) + offset.z * std::sin(angle), offset.y,
                     -offset.x * std::sin(angle) + offset.z * std::cos(angle));
}

// Renders warmup + frames frames; the camera orbits 1 degree per frame.
obscura::Result<Stats> run(obscura::Renderer& renderer, obscura::Scene scene, int frames,
                           int warmup) {
    std::vector<double> wall, gpu;
    const glm::vec3 eye0 = scene.camera.eye;
    for (int i = 0; i < warmup + frames; ++i) {
        scene.camera.eye = orbitEye(scene, eye0, i);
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

// The method against `baseline` on the same frames, interleaved (the order
// alternates) so that load from other processes hits both alike; the
// overhead is the median of the per-frame ratios. Also prints the first
// frame's structure build times (stats "*BuildMs") against the volume's
// load time, and the GPU memory of each structure either method used.
int runAgainstBaseline(obscura::Renderer& renderer, const obscura::Scene& scene,
                       const std::string& baseline, int frames, int warmup, double loadMs) {
    using namespace obscura;
    Scene base = scene;
    base.method = baseline;
    base.parameters = {};
    std::vector<double> wall[2], gpu[2], wallRatio, gpuRatio;
    const glm::vec3 eye0 = scene.camera.eye;
    for (int i = 0; i < warmup + frames; ++i) {
        Frame frame[2];
        for (int k = 0; k < 2; ++k) {
            const int which = (i + k) % 2;  // 0: the method, 1: the baseline
            Scene s = which == 0 ? scene : base;
            s.camera.eye = orbitEye(s, eye0, i);
            s.settings.frameIndex = static_cast<std::uint32_t>(i);
            auto f = renderer.render(s);
            if (!f) {
                std::fprintf(stderr, "obscura-bench: %s\n", f.message().c_str());
                return 4;
            }
            frame[which] = std::move(*f);
        }
        if (i == 0) {
            for (const auto& [key, value] : frame[0].stats) {
                if (key.size() < 3 || key.compare(key.size() - 2, 2, "Ms") != 0) continue;
                std::printf("first frame %s=%.1f ms\n", key.c_str(), value);
                if (key.size() > 7 && key.compare(key.size() - 7, 7, "BuildMs") == 0)
                    std::printf("build %s against the volume load %.1f ms: build/load %.2f\n",
                                key.c_str(), loadMs, value / loadMs);
            }
            for (int k = 0; k < 2; ++k) {
                std::printf("structures of %s: %.1f MiB\n",
                            k == 0 ? scene.method.c_str() : baseline.c_str(),
                            static_cast<double>(frame[k].structureBytes) / (1 << 20));
                for (const StructureUse& use : frame[k].structures)
                    std::printf("  %-48s %10.2f MiB\n", use.key.c_str(),
                                static_cast<double>(use.bytes) / (1 << 20));
            }
        }
        if (i < warmup) continue;
        for (int k = 0; k < 2; ++k) {
            wall[k].push_back(frame[k].wallMs);
            gpu[k].push_back(frame[k].gpuMs);
        }
        wallRatio.push_back(frame[0].wallMs / frame[1].wallMs);
        gpuRatio.push_back(frame[0].gpuMs / std::max(frame[1].gpuMs, 1e-9));
    }
    std::printf("%s median_ms=%.2f gpu_median_ms=%.2f\n", baseline.c_str(), medianOf(wall[1]),
                medianOf(gpu[1]));
    std::printf("%s median_ms=%.2f gpu_median_ms=%.2f\n", scene.method.c_str(), medianOf(wall[0]),
                medianOf(gpu[0]));
    std::printf(
        "overhead of %s against %s: wall %+.1f%%, gpu %+.1f%% (median of %d per-frame "
        "ratios, same run)\n",
        scene.method.c_str(), baseline.c_str(), 100.0 * (medianOf(wallRatio) - 1.0),
        100.0 * (medianOf(gpuRatio) - 1.0), frames);
    return 0;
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
    std::string baseline;
    app.add_option("--baseline", baseline,
                   "Also render every frame with this method (e.g. phong), interleaved, and "
                   "print the overhead ratio instead of the skipping comparison");
    CLI11_PARSE(app, argc, argv);

    const auto loadStart = std::chrono::steady_clock::now();
    auto scene = buildScene(options);
    const double loadMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - loadStart)
            .count();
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

    if (!baseline.empty()) {
        if (renderer.findMethod(baseline) == nullptr) {
            std::fprintf(stderr, "obscura-bench: unknown baseline method '%s'\n", baseline.c_str());
            return 2;
        }
        // The first frame builds the structures: never measure it.
        return runAgainstBaseline(renderer, *scene, baseline, frames, std::max(warmup, 1), loadMs);
    }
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
