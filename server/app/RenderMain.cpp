// obscura-render: renders one image of a volume offline. Progressive
// methods (the references) accumulate until every pixel has its full sample
// count, or until a target standard error, with progress on stderr.
#include <chrono>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "GlSession.h"
#include "ImageWriter.h"
#include "SceneOptions.h"
#include "SliceOptions.h"
#include "obscura/render/Renderer.h"
#include "obscura/volume/VolumeLoader.h"

namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

// --slice: a CPU multi-planar reconstruction, no GL context.
int writeSlice(const obscura::SceneOptions& options, const obscura::SliceOptions& slice,
               const std::string& output) {
    using namespace obscura;
    const auto loadStart = std::chrono::steady_clock::now();
    auto volume = loadSceneVolume(options.volume);
    if (!volume) {
        std::fprintf(stderr, "obscura-render: %s\n", volume.message().c_str());
        return 2;
    }
    const double loadMs = millisecondsSince(loadStart);
    auto size = parseSize(options.size);
    if (!size) {
        std::fprintf(stderr, "obscura-render: %s\n", size.message().c_str());
        return 2;
    }
    auto request = buildSliceRequest(slice, *volume, *size);
    if (!request) {
        std::fprintf(stderr, "obscura-render: %s\n", request.message().c_str());
        return 2;
    }
    const auto renderStart = std::chrono::steady_clock::now();
    auto image = renderSlice(*volume, *request);
    const double renderMs = millisecondsSince(renderStart);
    if (!image) {
        std::fprintf(stderr, "obscura-render: %s\n", image.message().c_str());
        return 4;
    }
    Frame frame;
    frame.width = image->width();
    frame.height = image->height();
    frame.rgba = image->toRgba();
    if (Status s = writeFrameImage(output, frame); !s) {
        std::fprintf(stderr, "obscura-render: %s\n", s.message().c_str());
        return 5;
    }
    const glm::dvec3 c = request->plane.center;
    std::printf(
        "wrote %s (%dx%d) %s slice at (%.2f, %.2f, %.2f) mm LPS, slab %.2f mm %s (%d samples): "
        "load %.1f ms, slice %.2f ms (CPU)\n",
        output.c_str(), frame.width, frame.height, slice.slice.c_str(), c.x, c.y, c.z,
        request->slabMm, slabModeName(request->slabMode), image->slabSamples, loadMs, renderMs);
    return 0;
}

double stat(const obscura::Frame& f, const char* name, double fallback) {
    auto it = f.stats.find(name);
    return it == f.stats.end() ? fallback : it->second;
}

// One frame for ordinary methods. A progressive method draws a batch (or a
// band of rows of one) per frame: keep rendering until it reports
// "converged" or its mean standard error reaches `targetSe`. Bounded: a run
// of frames as long as the image is tall without a new sample fails.
obscura::Result<obscura::Frame> renderUntilFinished(obscura::Renderer& renderer,
                                                    const obscura::Scene& scene, double targetSe) {
    auto frame = renderer.render(scene);
    if (!frame || frame->stats.count("converged") == 0) return frame;
    double lastSamples = stat(*frame, "samples", 0.0);
    int idle = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int frames = 1;; ++frames) {
        const double samples = stat(*frame, "samples", 0.0);
        const double se = stat(*frame, "standard_error", -1.0);
        if (samples != lastSamples || stat(*frame, "converged", 0.0) >= 1.0) {
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::fprintf(stderr, "obscura-render: %.0f samples per pixel, %d frames, %.1f s",
                         samples, frames, seconds);
            if (se >= 0.0) std::fprintf(stderr, ", standard error %.6f", se);
            std::fprintf(stderr, "\n");
            idle = 0;
        } else if (++idle > scene.viewport.y + 1) {
            return obscura::makeError("the progressive method stopped adding samples at " +
                                      std::to_string(static_cast<long>(samples)));
        }
        lastSamples = samples;
        if (stat(*frame, "converged", 0.0) >= 1.0) return frame;
        if (targetSe > 0.0 && se >= 0.0 && se <= targetSe) return frame;
        frame = renderer.render(scene);
        if (!frame) return frame;
    }
}

}  // namespace

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-render: render a volume to an image file.\nVolume formats: " +
                 supportedVolumeFormats()};
    SceneOptions options;
    options.addTo(app);
    std::string output;
    app.add_option("--out", output, "Output image (.png, .jpg, .tif, .exr)")->required();
    std::string lhistCache;
    addLhistCacheOption(app, lhistCache);
    int samples = 0;
    app.add_option("--samples", samples,
                   "Progressive methods: samples per pixel to accumulate (sets the method's "
                   "'samples' parameter; default: the method's own)")
        ->check(CLI::Range(1, 1048576));
    double targetSe = 0.0;
    app.add_option("--target-se", targetSe,
                   "Progressive methods: stop once the mean standard error of the pixels "
                   "(linear [0,1] units) is at most this, or the sample count is reached")
        ->check(CLI::Range(1e-9, 1.0));
    int frameTimeoutMs = 10000;
    addFrameTimeoutOption(app, frameTimeoutMs);
    SliceOptions slice;
    slice.addTo(app);
    CLI11_PARSE(app, argc, argv);
    if (slice.requested()) return writeSlice(options, slice, output);
    if (samples > 0) options.parameters.push_back("samples=" + std::to_string(samples));

    const auto loadStart = std::chrono::steady_clock::now();
    auto scene = buildScene(options);
    if (!scene) {
        std::fprintf(stderr, "obscura-render: %s\n", scene.message().c_str());
        return 2;
    }
    const double loadMs = millisecondsSince(loadStart);
    auto context = openGlSession(options.device);
    if (!context) {
        std::fprintf(stderr, "obscura-render: %s\n", context.message().c_str());
        return 3;
    }
    RenderLimits limits;
    limits.frameTimeout = std::chrono::milliseconds(frameTimeoutMs);
    Renderer renderer(std::size_t{2} << 30, limits);
    renderer.setBackgroundServices(offlineBackgroundServices(lhistCache));
    auto frame = renderUntilFinished(renderer, *scene, targetSe);
    if (!frame) {
        std::fprintf(stderr, "obscura-render: %s\n", frame.message().c_str());
        return 4;
    }
    if (Status s = writeFrameImage(output, *frame); !s) {
        std::fprintf(stderr, "obscura-render: %s\n", s.message().c_str());
        return 5;
    }
    const glm::ivec3 d = scene->volume->dims;
    std::printf(
        "wrote %s (%dx%d) volume %dx%dx%d %s, method %s: load %.1f ms, gpu %.2f ms, "
        "wall %.2f ms (last frame; the first builds the structures), structures %.2f MiB\n",
        output.c_str(), frame->width, frame->height, d.x, d.y, d.z,
        scalarTypeName(scene->volume->type), scene->method.c_str(), loadMs, frame->gpuMs,
        frame->wallMs, static_cast<double>(frame->structureBytes) / (1024.0 * 1024.0));
    if (frame->stats.count("converged"))
        std::printf("accumulated %.0f samples per pixel, standard error %.6f, %s\n",
                    stat(*frame, "samples", 0.0), stat(*frame, "standard_error", 0.0),
                    stat(*frame, "converged", 0.0) >= 1.0 ? "converged" : "target reached");
    return 0;
}
