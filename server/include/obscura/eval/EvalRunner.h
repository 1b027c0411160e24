#pragma once
// Runs scene x method x quality setting: renders, times (median of N after
// warm-up), measures memory and preprocessing, compares with the scene's
// reference and measures temporal flicker during the scene's sweep.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "obscura/eval/EvalScene.h"
#include "obscura/render/Renderer.h"

namespace obscura {

struct EvalOptions {
    std::vector<std::string> methods;  // empty: the scene's own list
    int runs = 5;                      // timed frames per setting (median)
    int warmup = 1;
    bool quick = false;  // CI: fewer runs, one setting, short sweeps
    std::filesystem::path outDir;
};

struct EvalRow {
    std::string scene, method, setting;
    double gpuMs = 0, wallMs = 0;
    double rmse = 0, psnr = 0, ssim = 0;
    double flicker = -1;  // method's frame-to-frame change / reference's; -1 without a sweep
    std::size_t memoryBytes = 0;
    double preprocessMs = 0;
    std::string status = "ok";        // ok, blank, black, error: ...
    std::string image, diffImage;     // paths relative to outDir
    std::vector<double> sweepErrors;  // RMSE per sweep step
};

struct EvalSceneResult {
    std::string scene, description, referenceMethod, referenceImage;
    double referenceMs = 0;
    std::vector<double> sweepAngles;
    std::vector<EvalRow> rows;
};

class EvalRunner {
  public:
    EvalRunner(Renderer& renderer, EvalOptions options)
        : mRenderer(renderer), mOptions(std::move(options)) {}
    // Progress lines go to `log`.
    Result<EvalSceneResult> run(const EvalScene& scene,
                                const std::function<void(const std::string&)>& log);

  private:
    Result<Frame> renderReference(const EvalScene& es, const Scene& scene);
    Renderer& mRenderer;
    EvalOptions mOptions;
};

}  // namespace obscura
