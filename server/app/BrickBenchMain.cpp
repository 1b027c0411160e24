// obscura-brickbench: the large-volume figures of docs/large-volumes.md.
// --mode bricked: opens a pyramid, times the first (coarse) frame and the
// first complete one from the open, then the steady frame time; --mode
// unbricked: loads the source volume whole and times the same frames. Run
// the two modes as separate processes (each reports its own peak RSS) on
// the same machine, one after the other, and compare their steady times.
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
    int minLevel = 0;
};

// Frames until one is complete (bricked) or just the first (unbricked).
int run(const Options& o) {
    auto gl = obscura::openGlSession("");
    if (!gl) {
        std::fprintf(stderr, "%s\n", gl.message().c_str());
        return 1;
    }
    const auto budget = static_cast<std::size_t>(o.budgetMb) << 20;
    const Clock::time_point t0 = Clock::now();
    obscura::Renderer renderer(budget);
    obscura::Scene scene;
    if (o.mode == "bricked") {
        auto file = obscura::PyramidFile::open(o.pyramid);
        if (!file) {
            std::fprintf(stderr, "%s\n", file.message().c_str());
            return 1;
        }
        auto bricked = std::make_shared<obscura::BrickedVolume>(
            std::make_shared<const obscura::PyramidFile>(std::move(*file)), budget / 4);
        // A small proxy: EA and phong never upload it.
        auto proxy = bricked->makeProxy(2048, std::size_t{32} << 20);
        if (!proxy) {
            std::fprintf(stderr, "%s\n", proxy.message().c_str());
            return 1;
        }
        scene = sceneFor(*proxy, 17, o.method, o.preset, o.size, bricked->valueRange());
        scene.bricked = bricked;
    } else {
        auto volume = obscura::loadVolume(o.source, {});
        if (!volume) {
            std::fprintf(stderr, "%s\n", volume.message().c_str());
            return 1;
        }
        auto shared = std::make_shared<const obscura::Volume>(std::move(*volume));
        scene = sceneFor(shared, 18, o.method, o.preset, o.size, shared->valueRange());
    }
    scene.settings.emptySpaceSkipping = !o.noSkip;
    scene.settings.minBrickLevel = o.minLevel;
    std::printf("open_s %.3f\n", secondsSince(t0));
    int frame = 0;
    double first = 0.0;
    for (; frame < o.maxFrames; ++frame) {
        scene.settings.frameIndex = static_cast<std::uint32_t>(frame);
        auto f = renderer.render(scene);
        if (!f) {
            std::fprintf(stderr, "%s\n", f.message().c_str());
            return 1;
        }
        if (frame == 0) {
            first = secondsSince(t0);
            std::printf("first_frame_s %.3f level %.0f\n", first,
                        f->stats.count("brickLevel") ? f->stats.at("brickLevel") : 0.0);
        }
        const auto done = f->stats.find("converged");
        if (done == f->stats.end() || done->second >= 1.0) {
            std::printf("complete_frame_s %.3f frames %d level %.0f resident %.0f\n",
                        secondsSince(t0), frame + 1,
                        f->stats.count("brickLevel") ? f->stats.at("brickLevel") : 0.0,
                        f->stats.count("bricksResident") ? f->stats.at("bricksResident") : 0.0);
            break;
        }
    }
    std::vector<double> wall;
    for (int i = 0; i < o.frames; ++i) {
        scene.settings.frameIndex = static_cast<std::uint32_t>(frame + 1 + i);
        auto f = renderer.render(scene);
        if (!f) return 1;
        wall.push_back(f->wallMs);
    }
    std::printf("steady_ms %.1f (median of %d, %dx%d %s)\n", medianOf(wall), o.frames, o.size,
                o.size, o.method.c_str());
    std::printf("peak_rss_mib %.0f\n", peakRssMiB());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Large-volume figures: bricked or unbricked"};
    Options o;
    app.add_option("--mode", o.mode, "bricked | unbricked")
        ->check(CLI::IsMember({"bricked", "unbricked"}));
    app.add_option("--pyramid", o.pyramid, "the .obpyr of the volume (bricked)");
    app.add_option("--source", o.source, "the volume file (unbricked)");
    app.add_option("--method", o.method, "emission-absorption | phong");
    app.add_option("--tf", o.preset, "TF preset");
    app.add_option("--size", o.size, "viewport edge")->check(CLI::Range(16, 4096));
    app.add_option("--frames", o.frames, "steady frames")->check(CLI::Range(1, 1000));
    app.add_option("--budget-mb", o.budgetMb, "GPU memory budget")->check(CLI::Range(16, 1048576));
    app.add_flag("--no-skip", o.noSkip, "no empty-space skipping");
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
