// obscura-lhist: runs the lhist method's TF-independent preprocessing on one
// volume and prints the time of each stage and the memory it took
// (docs/methods/lhist-preprocessing.md); optionally stores the result in the
// cache directory the server and obscura-render read.
#include <chrono>
#include <cstdio>
#include <thread>

#include <sys/resource.h>
#include <CLI/CLI.hpp>

#include "LhistEq2Benchmark.h"
#include "SceneOptions.h"
#include "obscura/render/Scene.h"
#include "render/lhist/LhistCache.h"
#include "render/lhist/LhistPreprocess.h"

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-lhist: lhist preprocessing (local histograms, packing, LBG) of a volume"};
    std::string volumeSpec;
    LhistParameters parameters;
    int threads = 0;
    std::string cacheDir;
    app.add_option("--volume", volumeSpec, "Volume file or demo:NAME[:SIZE]")->required();
    app.add_option("--radius", parameters.radius, "Sphere radius r")->capture_default_str();
    app.add_option("--clusters", parameters.clusters, "nc")->capture_default_str();
    app.add_option("--bins", parameters.bins, "Histogram bins")->capture_default_str();
    app.add_option("--packed-bins", parameters.packedBins, "Bins after packing")
        ->capture_default_str();
    app.add_option("--training", parameters.trainingSamples, "LBG training histograms")
        ->capture_default_str();
    app.add_option("--iterations", parameters.lbgIterations, "Lloyd passes per codebook size")
        ->capture_default_str();
    app.add_option("--seed", parameters.seed, "Training subset seed")->capture_default_str();
    app.add_option("--threads", threads, "Worker threads (0: all cores)")->capture_default_str();
    app.add_option("--cache", cacheDir, "Store the result in this cache directory");
    bool gpuEq2 = false;
    std::string device;
    app.add_flag("--gpu-eq2", gpuEq2,
                 "Instead: time the local histograms (Eq. 2, packed) of every voxel on the CPU "
                 "and with the compute shader, and compare them");
    app.add_option("--device", device, "EGL device for --gpu-eq2");
    CLI11_PARSE(app, argc, argv);

    auto volume = loadSceneVolume(volumeSpec);
    if (!volume) {
        std::fprintf(stderr, "obscura-lhist: %s\n", volume.message().c_str());
        return 2;
    }
    if (gpuEq2) return runLhistEq2Benchmark(*volume, parameters, threads, device);
    const auto start = std::chrono::steady_clock::now();
    std::string lastStage;
    LhistPreprocessStats stats;
    auto result = computeClusteredHistograms(
        *volume, parameters,
        [&](double, std::string_view stage) {
            if (stage != lastStage) {
                lastStage = std::string(stage);
                std::fprintf(stderr, "  %s...\n", lastStage.c_str());
            }
        },
        nullptr, &stats, threads);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!result) {
        std::fprintf(stderr, "obscura-lhist: %s\n", result.message().c_str());
        return 3;
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const glm::ivec3 d = volume->dims;
    std::printf(
        "%s %dx%dx%d r=%d nc=%d bins=%d packed=%d training=%zu (%zu distinct) threads=%d: "
        "total %.2f s "
        "(packing %.3f, training histograms %.3f, clustering %.2f, assigning %.2f), working "
        "set %.1f MiB, peak RSS %.1f MiB, result %.1f MiB, distortion %.3g\n",
        volumeSpec.c_str(), d.x, d.y, d.z, parameters.radius, parameters.clusters, parameters.bins,
        parameters.packedBins, stats.trainingHistograms, stats.distinctTrainingHistograms,
        stats.threads, total, stats.packingSeconds, stats.trainingHistogramSeconds,
        stats.clusteringSeconds, stats.assigningSeconds,
        static_cast<double>(stats.peakWorkingBytes) / 1048576.0,
        static_cast<double>(usage.ru_maxrss) / 1024.0,
        static_cast<double>((*result)->memoryBytes()) / 1048576.0, stats.finalDistortion);
    if (!cacheDir.empty()) {
        LhistCache cache(cacheDir);
        if (Status s = cache.store(volumeFingerprint(*volume), parameters, **result); !s) {
            std::fprintf(stderr, "obscura-lhist: %s\n", s.message().c_str());
            return 4;
        }
        std::printf("stored %s\n",
                    cache.pathFor(volumeFingerprint(*volume), parameters).string().c_str());
    }
    return 0;
}
