// obscura-brickbench: the large-volume figures of docs/large-volumes.md.
// --mode bricked: opens a pyramid, times the first (coarse) frame and the
// first complete one from the open, then the steady frame time; --mode
// unbricked: loads the source volume whole and times the same frames (each
// reports its own peak RSS); --mode interleaved: both in one process, their
// steady frames alternating, and the median of the per-pair ratios (the
// figure to compare on a shared machine, whose load changes by the minute).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "GlSession.h"
#include "obscura/render/BrickedVolume.h"
#include "obscura/render/Renderer.h"
#include "obscura/volume/VolumeLoader.h"

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

double peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

double medianOf(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

obscura::Scene sceneFor(std::shared_ptr<const obscura::Volume> volume, std::uint64_t id,
                        const std::string& method, const std::string& preset, int size,
                        obscura::ValueRange range) {
    obscura::Scene scene;
    scene.volume = std::move(volume);
    scene.volumeId = id;
    auto tf = obscura::TransferFunction::load(preset, range);
    if (tf) scene.transferFunction = std::move(*tf);
    scene.camera = obscura::Camera::orbit(30.0f, 20.0f, 2.6f, scene.boundingRadius());
    scene.viewport = {size, size};
    scene.method = method;
    return scene;
}

struct Options {
    std::string mode = "bricked";
    std::string pyramid;
    std::string source;
    std::string method = "emission-absorption";
    std::string preset = "generic";
    int size = 512;
    int frames = 10;
    int budgetMb = 2048;
    int maxFrames = 2000;
    bool noSkip = false;
    bool count = false;
    int minLevel = 0;
};

// The scene of a mode: the pyramid (bricked) or the whole volume.
obscura::Result<obscura::Scene> openScene(const Options& o, const std::string& mode,
                                          std::size_t budget) {
    obscura::Scene scene;
    if (mode == "bricked") {
        auto file = obscura::PyramidFile::open(o.pyramid);
        if (!file) return file.error();
        auto bricked = std::make_shared<obscura::BrickedVolume>(
            std::make_shared<const obscura::PyramidFile>(std::move(*file)), budget / 4);
        // A small proxy: EA and phong never upload it.
        auto proxy = bricked->makeProxy(2048, std::size_t{32} << 20);
        if (!proxy) return proxy.error();
        scene = sceneFor(*proxy, 17, o.method, o.preset, o.size, bricked->valueRange());
        scene.bricked = bricked;
    } else {
        auto volume = obscura::loadVolume(o.source, {});
        if (!volume) return volume.error();
        auto shared = std::make_shared<const obscura::Volume>(std::move(*volume));
        scene = sceneFor(shared, 18, o.method, o.preset, o.size, shared->valueRange());
    }
    scene.settings.emptySpaceSkipping = !o.noSkip;
    scene.settings.minBrickLevel = o.minLevel;
    scene.settings.countRaySamples = o.count;
    return scene;
}

double statOf(const obscura::Frame& f, const char* name) {
    const auto it = f.stats.find(name);
    return it == f.stats.end() ? 0.0 : it->second;
}

// Frames from t0 until one is complete (bricked) or just the first
// (unbricked); prints the first and the complete frame's times.
bool renderUntilComplete(obscura::Renderer& renderer, obscura::Scene& scene, const Options& o,
                         Clock::time_point t0, const char* label) {
    for (int frame = 0; frame < o.maxFrames; ++frame) {
        scene.settings.frameIndex = static_cast<std::uint32_t>(frame);
        auto f = renderer.render(scene);
        if (!f) {
            std::fprintf(stderr, "%s\n", f.message().c_str());
            return false;
        }
        if (frame == 0)
            std::printf("%sfirst_frame_s %.3f level %.0f\n", label, secondsSince(t0),
                        statOf(*f, "brickLevel"));
        const auto done = f->stats.find("converged");
        if (done == f->stats.end() || done->second >= 1.0) {
            std::printf("%scomplete_frame_s %.3f frames %d level %.0f resident %.0f\n", label,
                        secondsSince(t0), frame + 1, statOf(*f, "brickLevel"),
                        statOf(*f, "bricksResident"));
            return true;
        }
    }
    std::fprintf(stderr, "no complete frame after %d frames\n", o.maxFrames);
    return false;
}

struct Steady {
    double ms = 0.0;
    double iterations = 0.0;
};

Steady steadyFrame(obscura::Renderer& renderer, obscura::Scene& scene, std::uint32_t index) {
    scene.settings.frameIndex = index;
    auto f = renderer.render(scene);
    if (!f) return {-1.0, 0.0};
    return {f->wallMs, statOf(*f, "rayIterations")};
}

void printSteady(const char* label, const std::vector<double>& ms,
                 const std::vector<double>& iterations, const Options& o) {
    std::printf("%ssteady_ms %.1f (median of %zu, %dx%d %s)\n", label, medianOf(ms), ms.size(),
                o.size, o.size, o.method.c_str());
    if (o.count)
        std::printf("%smarch_iterations %.0f (median per frame: samples and leaps)\n", label,
                    medianOf(iterations));
}

// One mode: open, frames until complete, then the steady frame time.
int runOne(const Options& o, obscura::Renderer& renderer, std::size_t budget) {
    const Clock::time_point t0 = Clock::now();
    auto scene = openScene(o, o.mode, budget);
    if (!scene) {
        std::fprintf(stderr, "%s\n", scene.message().c_str());
        return 1;
    }
    std::printf("open_s %.3f\n", secondsSince(t0));
    if (!renderUntilComplete(renderer, *scene, o, t0, "")) return 1;
    std::vector<double> ms, iterations;
    for (int i = 0; i < o.frames; ++i) {
        const Steady s = steadyFrame(renderer, *scene, static_cast<std::uint32_t>(o.maxFrames + i));
        if (s.ms < 0.0) return 1;
        ms.push_back(s.ms);
        iterations.push_back(s.iterations);
    }
    printSteady("", ms, iterations, o);
    return 0;
}

// Both modes in one process, their steady frames interleaved (bricked,
// unbricked, bricked, ...), so both see the same load: the ratio is taken
// per pair and its median reported.
int runInterleaved(const Options& o, obscura::Renderer& renderer, std::size_t budget) {
    // Each mode's times from its own open.
    const Clock::time_point t0 = Clock::now();
    auto bricked = openScene(o, "bricked", budget);
    if (!bricked) {
        std::fprintf(stderr, "%s\n", bricked.message().c_str());
        return 1;
    }
    if (!renderUntilComplete(renderer, *bricked, o, t0, "bricked_")) return 1;
    const Clock::time_point t1 = Clock::now();
    auto whole = openScene(o, "unbricked", budget);
    if (!whole) {
        std::fprintf(stderr, "%s\n", whole.message().c_str());
        return 1;
    }
    if (!renderUntilComplete(renderer, *whole, o, t1, "unbricked_")) return 1;
    std::vector<double> b, u, bi, ui, ratio;
    for (int i = 0; i < o.frames; ++i) {
        const auto index = static_cast<std::uint32_t>(o.maxFrames + i);
        const Steady sb = steadyFrame(renderer, *bricked, index);
        const Steady su = steadyFrame(renderer, *whole, index);
        if (sb.ms < 0.0 || su.ms < 0.0) return 1;
        b.push_back(sb.ms);
        u.push_back(su.ms);
        bi.push_back(sb.iterations);
        ui.push_back(su.iterations);
        ratio.push_back(sb.ms / su.ms);
        std::printf("pair %d bricked %.1f unbricked %.1f ms\n", i, sb.ms, su.ms);
    }
    printSteady("bricked_", b, bi, o);
    printSteady("unbricked_", u, ui, o);
    std::printf("ratio %.2f (median of per-pair bricked / unbricked)\n", medianOf(ratio));
    return 0;
}

int run(const Options& o) {
    auto gl = obscura::openGlSession("");
    if (!gl) {
        std::fprintf(stderr, "%s\n", gl.message().c_str());
        return 1;
    }
    const auto budget = static_cast<std::size_t>(o.budgetMb) << 20;
    obscura::Renderer renderer(budget);
    const int status =
        o.mode == "interleaved" ? runInterleaved(o, renderer, budget) : runOne(o, renderer, budget);
    std::printf("peak_rss_mib %.0f\n", peakRssMiB());
    return status;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Large-volume figures: bricked or unbricked"};
    Options o;
    app.add_option("--mode", o.mode,
                   "bricked | unbricked | interleaved (both, steady frames alternating)")
        ->check(CLI::IsMember({"bricked", "unbricked", "interleaved"}));
    app.add_option("--pyramid", o.pyramid, "the .obpyr of the volume (bricked)");
    app.add_option("--source", o.source, "the volume file (unbricked)");
    app.add_option("--method", o.method, "emission-absorption | phong");
    app.add_option("--tf", o.preset, "TF preset");
    app.add_option("--size", o.size, "viewport edge")->check(CLI::Range(16, 4096));
    app.add_option("--frames", o.frames, "steady frames")->check(CLI::Range(1, 1000));
    app.add_option("--budget-mb", o.budgetMb, "GPU memory budget")->check(CLI::Range(16, 1048576));
    app.add_flag("--no-skip", o.noSkip, "no empty-space skipping");
    app.add_flag("--count", o.count, "count the march's iterations (samples and leaps)");
    app.add_option("--min-level", o.minLevel, "finest pyramid level drawn")
        ->check(CLI::Range(0, 23));
    CLI11_PARSE(app, argc, argv);
    try {
        return run(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "obscura-brickbench: %s\n", e.what());
        return 1;
    }
}
