#pragma once
// Runs scene x method x quality setting: renders, times (median of N after
// warm-up), measures memory and preprocessing, and compares with the
// scene's finished reference on every frame of its sweep (errors averaged
// over the sweep, flicker as temporal error). docs/methods/evaluation.md
// defines every figure.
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
    bool quick = false;             // CI: fewer runs, one setting, short sweeps
    double pixelsPerDegree = 67.0;  // FLIP's viewing condition
    std::filesystem::path outDir;
};

struct EvalRow {
    std::string scene, method, setting;
    double gpuMs = 0, wallMs = 0;
    bool measured = false;  // error figures below are valid
    // Means over the evaluated frames (the sweep's, or the scene's one),
    // all on display-encoded sRGB.
    double rmse = 0, psnr = 0, ssim = 0, flip = 0, banding = 0;
    double bandRatio = 0;         // bandEnergyRatio against the reference (Banding.h)
    double bandRatioMatched = 0;  // brightnessMatchedBandRatio (Banding.h)
    double flicker = -1;          // RMS temporal error over the sweep; -1 without a sweep
    double referenceSe = 0;       // the scene's reference standard error (display units)
    std::size_t memoryBytes = 0;
    double preprocessMs = 0;
    // ok, "ok (ties A B)" (RMSE within 2 reference_se of those rows), blank,
    // black, error: ..., reference unfinished: ...
    std::string status = "ok";
    std::string image, diffImage;     // paths relative to outDir
    std::vector<double> sweepErrors;  // RMSE per sweep step
    std::vector<double> sweepFlip;    // FLIP per sweep step
};

struct EvalSceneResult {
    std::string scene, description, referenceMethod, referenceImage;
    std::string status = "ok";  // or why the scene yields no error figures
    double referenceMs = 0;
    double referenceSe = 0;  // RMS over the evaluated frames, display units
    std::vector<double> sweepAngles;
    std::vector<EvalRow> rows;
};

// Whether a row's status counts as a success.
bool isOkStatus(const std::string& status);

class EvalRunner {
  public:
    EvalRunner(Renderer& renderer, EvalOptions options)
        : mRenderer(renderer), mOptions(std::move(options)) {}
    // Progress lines go to `log`. A reference that does not finish gives a
    // result whose status says so and whose rows carry no error figures.
    Result<EvalSceneResult> run(const EvalScene& scene,
                                const std::function<void(const std::string&)>& log);

  private:
    Renderer& mRenderer;
    EvalOptions mOptions;
};

}  // namespace obscura
