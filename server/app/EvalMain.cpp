// obscura-eval: every scene x method x quality setting against the scene's
// reference; writes results.csv/json, SVG charts and an HTML report.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>

#include "GlSession.h"
#include "SceneOptions.h"
#include "obscura/eval/EvalReport.h"
#include "obscura/eval/EvalRunner.h"

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-eval: speed versus accuracy of the render methods"};
    std::vector<std::string> scenes;
    std::string methods;
    std::string out = "eval-out";
    std::string dataDir = OBSCURA_DEFAULT_DATA_DIR;
    std::string device;
    EvalOptions options;
    app.add_option("--scenes", scenes, "Scene files or directories of *.json scenes")->required();
    app.add_option("--methods", methods, "Comma-separated methods (default: each scene's list)");
    app.add_option("--out", out, "Output directory")->capture_default_str();
    app.add_option("--data", dataDir, "Directory datasets are resolved against")
        ->capture_default_str();
    app.add_option("--runs", options.runs, "Timed frames per setting (median)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_flag("--quick", options.quick,
                 "CI mode: one setting, 2 timed runs, short sweeps and references");
    app.add_option("--ppd", options.pixelsPerDegree,
                   "FLIP viewing condition: pixels per degree of visual angle")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    app.add_option("--device", device, "EGL device");
    int frameTimeoutMs = 10000;
    addFrameTimeoutOption(app, frameTimeoutMs);
    std::string lhistCache;
    addLhistCacheOption(app, lhistCache);
    CLI11_PARSE(app, argc, argv);

    std::stringstream list(methods);
    for (std::string m; std::getline(list, m, ',');)
        if (!m.empty()) options.methods.push_back(m);
    options.outDir = out;

    std::vector<std::filesystem::path> files;
    for (const std::string& s : scenes) {
        if (std::filesystem::is_directory(s)) {
            for (const auto& e : std::filesystem::directory_iterator(s))
                if (e.path().extension() == ".json") files.push_back(e.path());
        } else {
            files.emplace_back(s);
        }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
        std::fprintf(stderr, "obscura-eval: no scene files found\n");
        return 2;
    }
    auto context = openGlSession(device);
    if (!context) {
        std::fprintf(stderr, "obscura-eval: %s\n", context.message().c_str());
        return 3;
    }
    RenderLimits limits;
    limits.frameTimeout = std::chrono::milliseconds(frameTimeoutMs);
    Renderer renderer(std::size_t{2} << 30, limits);
    renderer.setBackgroundServices(offlineBackgroundServices(lhistCache));
    EvalRunner runner(renderer, options);
    std::vector<EvalSceneResult> results;
    int failures = 0;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < files.size(); ++i) {
        std::printf("[%zu/%zu] %s\n", i + 1, files.size(), files[i].string().c_str());
        std::fflush(stdout);
        auto scene = loadEvalScene(files[i], dataDir);
        if (!scene) {
            std::fprintf(stderr, "obscura-eval: %s\n", scene.message().c_str());
            ++failures;
            continue;
        }
        auto result = runner.run(*scene, [](const std::string& line) {
            std::printf("  %s\n", line.c_str());
            std::fflush(stdout);
        });
        if (!result) {
            std::fprintf(stderr, "obscura-eval: %s\n", result.message().c_str());
            ++failures;
            continue;
        }
        if (result->status != "ok") {
            std::fprintf(stderr, "obscura-eval: %s: %s\n", result->scene.c_str(),
                         result->status.c_str());
            ++failures;
        }
        for (const EvalRow& row : result->rows)
            if (!isOkStatus(row.status)) ++failures;
        results.push_back(std::move(*result));
    }
    if (Status s = writeEvalReport(out, results); !s) {
        std::fprintf(stderr, "obscura-eval: %s\n", s.message().c_str());
        return 4;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "wrote %s/results.csv, results.json, report.html (%zu scenes, %.1f s, %d failures)\n",
        out.c_str(), results.size(), seconds, failures);
    return failures == 0 ? 0 : 1;
}
