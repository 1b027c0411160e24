// The evaluation harness only reports errors against finished references
// (docs/methods/evaluation.md): a reference that cannot finish within its
// frame budget fails the scene with no error figures; a finished one
// reports its standard error and every metric. obscura-render accumulates a
// progressive method to its sample count instead of writing the first band.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "GlTestSupport.h"
#include "obscura/eval/EvalReport.h"
#include "obscura/eval/EvalRunner.h"

namespace obscura {
namespace {

namespace fs = std::filesystem;

// reference-ao on a 64^2 view whose batches are split into 8 bands of rows
// (64^2 pixels x 4 samples x 32 steps per ray over the smallest
// stepsPerFrame), 4 batches of 4 samples: 32 frames to finish.
std::string sceneJson(int maxFrames, bool sweep) {
    std::string json = R"({
      "name": "harness", "dataset": "demo:phantom:32", "tf": "generic",
      "viewport": [64, 64],
      "methods": {"emission-absorption": {}, "phong": {}},
      "reference": {"method": "reference-ao", "frames": 4, "maxFrames": )" +
                       std::to_string(maxFrames) + R"(, "step": 0.5,
        "parameters": {"radius": 16, "samplesPerFrame": 4, "samples": 16,
                       "stepsPerFrame": 65536}},
      "settings": [{"name": "default", "step": 0.5}])";
    if (sweep) json += R"(, "sweep": {"kind": "camera-azimuth", "from": 0, "to": 6, "frames": 2})";
    return json + "}";
}

class EvalRunnerGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("obscura-eval-gl-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    Result<EvalSceneResult> run(const std::string& json) {
        std::ofstream(dir / "scene.json") << json;
        auto scene = loadEvalScene(dir / "scene.json", dir);
        if (!scene) return scene.error();
        EvalOptions options;
        options.quick = true;
        options.outDir = dir / "out";
        EvalRunner runner(test::sharedRenderer(), options);
        return runner.run(
            *scene, [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); });
    }
    fs::path dir;
};

TEST_F(EvalRunnerGLTest, UnfinishedReferenceFailsTheSceneWithoutErrorFigures) {
    // 4 frames draw half the bands of the first batch: half the rows are
    // still black. (The old harness rendered `frames` frames and reported
    // RMSE against that image with status ok.)
    auto result = run(sceneJson(4, false));
    ASSERT_TRUE(result) << result.message();
    EXPECT_TRUE(result->status.starts_with("reference unfinished")) << result->status;
    ASSERT_EQ(result->rows.size(), 2u);
    for (const EvalRow& row : result->rows) {
        EXPECT_FALSE(row.measured);
        EXPECT_FALSE(isOkStatus(row.status)) << row.status;
    }
    // The CSV carries the status and leaves every figure empty.
    ASSERT_TRUE(writeEvalReport(dir / "out", {*result}));
    std::ifstream csv(dir / "out" / "results.csv");
    std::string header, line;
    std::getline(csv, header);
    EXPECT_EQ(header, EVAL_CSV_HEADER);
    std::getline(csv, line);
    EXPECT_NE(line.find(",,,,,,,,,,,"), std::string::npos) << line;
    EXPECT_NE(line.find("reference unfinished"), std::string::npos) << line;
}

TEST_F(EvalRunnerGLTest, FinishedReferenceGivesItsStandardErrorAndEveryMetric) {
    auto result = run(sceneJson(100000, true));
    ASSERT_TRUE(result) << result.message();
    EXPECT_EQ(result->status, "ok");
    EXPECT_GT(result->referenceSe, 0.0);
    EXPECT_LT(result->referenceSe, 0.2);
    ASSERT_EQ(result->rows.size(), 2u);
    for (const EvalRow& row : result->rows) {
        EXPECT_TRUE(row.measured);
        EXPECT_TRUE(isOkStatus(row.status)) << row.status;
        EXPECT_GT(row.flip, 0.0);
        EXPECT_LT(row.flip, 1.0);
        EXPECT_GT(row.banding, 0.0);
        EXPECT_GE(row.flicker, 0.0);  // two sweep views: one transition
        EXPECT_EQ(row.sweepFlip.size(), 2u);
        EXPECT_DOUBLE_EQ(row.referenceSe, result->referenceSe);
    }
}

// "phong@matte" is phong with parameters of its own, measured against
// the same reference (the old harness took the key for a method's name
// and failed the row: unknown method).
TEST_F(EvalRunnerGLTest, AVariantOfAMethodIsMeasuredAgainstTheSameReference) {
    std::string json = sceneJson(100000, false);
    const std::string methods = R"("methods": {"emission-absorption": {}, "phong": {}})";
    json.replace(json.find(methods), methods.size(),
                 R"("methods": {"phong": {}, "phong@matte": {"specular": 0, "ambient": 0.6}})");
    auto result = run(json);
    ASSERT_TRUE(result) << result.message();
    ASSERT_EQ(result->status, "ok");
    ASSERT_EQ(result->rows.size(), 2u);
    EXPECT_EQ(result->rows[0].method, "phong");
    EXPECT_EQ(result->rows[1].method, "phong@matte");
    for (const EvalRow& row : result->rows) EXPECT_TRUE(isOkStatus(row.status)) << row.status;
    // Its own parameters: another image, so another error.
    EXPECT_GT(std::abs(result->rows[0].rmse - result->rows[1].rmse), 1e-3);
}

struct CommandResult {
    int status = -1;
    std::string output;
};

CommandResult runCommand(const std::string& command) {
    CommandResult result;
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return result;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) result.output += buffer;
    result.status = ::pclose(pipe);
    return result;
}

// Rows of an RGB8 image with any non-black pixel.
int rowsWithContent(const fs::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) return -1;
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<unsigned char> pixels(static_cast<std::size_t>(spec.width) *
                                      static_cast<std::size_t>(spec.height) *
                                      static_cast<std::size_t>(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data())) return -1;
    int rows = 0;
    const std::size_t rowBytes = static_cast<std::size_t>(spec.width * spec.nchannels);
    for (int y = 0; y < spec.height; ++y) {
        bool content = false;
        for (std::size_t i = 0; i < rowBytes; ++i)
            content = content || pixels[static_cast<std::size_t>(y) * rowBytes + i] > 0;
        rows += content ? 1 : 0;
    }
    return rows;
}

TEST_F(EvalRunnerGLTest, RenderCliAccumulatesAProgressiveMethodToItsSampleCount) {
    const fs::path out = dir / "ref.png";
    const auto run = runCommand(std::string(OBSCURA_RENDER_BINARY) +
                                " --volume demo:phantom:32 --method reference-ao --size 64x64"
                                " --param radius=16 --param samplesPerFrame=4"
                                " --param stepsPerFrame=65536 --samples 16 --out " +
                                out.string());
    ASSERT_EQ(run.status, 0) << run.output;
    // Progress on stderr, one line per completed batch, and the final count.
    EXPECT_NE(run.output.find("obscura-render: 8 samples per pixel"), std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("accumulated 16 samples per pixel"), std::string::npos) << run.output;
    // The whole object is drawn, not the first of 8 bands of rows (8 rows):
    // the phantom spans most of the image's height.
    EXPECT_GT(rowsWithContent(out), 32) << run.output;
}

TEST_F(EvalRunnerGLTest, RenderCliStopsAtATargetStandardError) {
    const fs::path out = dir / "ref.png";
    const auto run = runCommand(std::string(OBSCURA_RENDER_BINARY) +
                                " --volume demo:phantom:32 --method reference-ao --size 32x32"
                                " --param radius=4 --param samplesPerFrame=4 --samples 4096"
                                " --target-se 0.5 --out " +
                                out.string());
    ASSERT_EQ(run.status, 0) << run.output;
    // SE exists from two batches on, and 0.5 is reached at once.
    EXPECT_NE(run.output.find("accumulated 8 samples per pixel"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("target reached"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace obscura
