// obscura-cli against a real server: a script that touches every command
// runs to the end, saves frames that decode and a PNG screenshot whose
// pixels match the checksum the server sent, and prints per-command
// latencies; the bench prints its figures, with heavy neighbours too.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "SessionTestSupport.h"
#include "obscura/protocol/Crc32.h"

namespace obscura {
namespace {

namespace fs = std::filesystem;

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

class CliGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        server = std::make_unique<test::ServerProcess>();
        ASSERT_TRUE(server->ok()) << "obscura-server did not start";
        dir = fs::temp_directory_path() / ("obscura-cli-test-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override {
        fs::remove_all(dir);
        if (server) {
            EXPECT_EQ(server->stop(), 0) << "server did not shut down cleanly";
        }
    }
    std::string cli(const std::string& args) const {
        return std::string(OBSCURA_CLI_BINARY) +
               " --url ws://127.0.0.1:" + std::to_string(server->port()) + " " + args;
    }
    std::unique_ptr<test::ServerProcess> server;
    fs::path dir;
};

TEST_F(CliGLTest, ScriptSavesDecodableFramesAndScreenshot) {
    const fs::path script = dir / "session.obscura";
    std::ofstream(script) << "# every command once\n"
                             "open demo:phantom:32\n"
                             "viewport 64 64\n"
                             "quality interactive_scale=0.5 jpeg_quality=80\n"
                             "tf ct-bone\n"
                             "method phong\n"
                             "camera orbit 30 20 90\n"
                             "wait 300\n"
                             "still\n"
                             "pick 32 32\n"
                             "pick 0 0\n"
                             "screenshot shot.png\n"
                             "stats\n"
                             "sleep 10\n";
    const fs::path out = dir / "out";
    const auto run = runCommand(cli("--script " + script.string() + " --out " + out.string()));
    ASSERT_EQ(run.status, 0) << run.output;
    // A latency line per command, pick results printed.
    for (const char* command : {"open", "viewport", "camera", "still", "screenshot", "stats"})
        EXPECT_NE(run.output.find(std::string(": ") + command + " "), std::string::npos)
            << command << " missing in\n"
            << run.output;
    EXPECT_NE(run.output.find("pick 32 32: position"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("pick 0 0: miss"), std::string::npos) << run.output;

    int jpegs = 0;
    int fullSize = 0;
    for (const auto& entry : fs::directory_iterator(out)) {
        if (entry.path().extension() != ".jpg") continue;
        std::ifstream in(entry.path(), std::ios::binary);
        std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
        auto image = client::decodeJpeg(bytes);
        ASSERT_TRUE(image.ok()) << entry.path() << ": " << image.error();
        // Frames of the default viewport may precede `viewport 64 64`.
        fullSize += image->width == 64 && image->height == 64;
        ++jpegs;
    }
    EXPECT_GE(jpegs, 2) << "an interactive and a final frame at least";
    EXPECT_GE(fullSize, 1) << "no 64x64 final frame saved";

    // The screenshot decodes to 64x64 RGBA and matches the printed CRC-32.
    const fs::path shot = out / "shot.png";
    ASSERT_TRUE(fs::exists(shot));
    auto input = OIIO::ImageInput::open(shot.string());
    ASSERT_TRUE(input);
    const OIIO::ImageSpec& spec = input->spec();
    ASSERT_EQ(spec.width, 64);
    ASSERT_EQ(spec.height, 64);
    ASSERT_EQ(spec.nchannels, 4);
    std::vector<std::uint8_t> rgba(64 * 64 * 4);
    ASSERT_TRUE(input->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, rgba.data()));
    std::ostringstream crc;
    crc << "crc32 " << std::hex << protocol::crc32(rgba) << ")";
    EXPECT_NE(run.output.find(crc.str()), std::string::npos) << run.output;
}

TEST_F(CliGLTest, FailingCommandStopsTheScriptWithItsError) {
    const fs::path script = dir / "bad.obscura";
    std::ofstream(script) << "open demo:no-such-volume\nstats\n";
    const auto run = runCommand(cli("--script " + script.string()));
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.output.find("line 1: 'open demo:no-such-volume' failed: not_found"),
              std::string::npos)
        << run.output;
    EXPECT_EQ(run.output.find(": stats "), std::string::npos) << "ran past the failure";
}

// `tf NAME` takes the server's presets (list_presets): an unknown name fails
// and lists what the server offers, the CLI having none of its own.
TEST_F(CliGLTest, TfNamesTheServersPresets) {
    const fs::path script = dir / "tf.obscura";
    std::ofstream(script) << "open demo:phantom:16\ntf ct-skin-bone\ntf no-such-preset\n";
    const auto run = runCommand(cli("--script " + script.string()));
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.output.find("line 2: tf "), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("unknown TF preset 'no-such-preset'; the server offers: "
                              "ct-skin-bone, ct-bone"),
              std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("line 3: 'tf no-such-preset' failed"), std::string::npos)
        << run.output;
}

TEST_F(CliGLTest, BenchPrintsLatencyFigures) {
    const auto run = runCommand(cli("--bench --frames 5 --size 64 --dataset demo:phantom:32"));
    ASSERT_EQ(run.status, 0) << run.output;
    for (const char* line : {"set_camera -> frame  median", "server overhead", "frames/s"})
        EXPECT_NE(run.output.find(line), std::string::npos) << run.output;
}

// The key=value numbers of the last line starting with `prefix`; empty
// when there is none or a value is not a number.
std::map<std::string, double> lastLineValues(const std::string& output, const std::string& prefix) {
    std::istringstream in(output);
    std::string line, last;
    while (std::getline(in, line))
        if (line.rfind(prefix, 0) == 0) last = line;
    std::map<std::string, double> values;
    const std::regex pair(R"((?:^| )([a-z0-9_]+)=(\S+))");
    for (auto it = std::sregex_iterator(last.begin(), last.end(), pair);
         it != std::sregex_iterator(); ++it) {
        std::size_t used = 0;
        const std::string text = (*it)[2];
        try {
            values[(*it)[1]] = std::stod(text, &used);
        } catch (const std::exception&) {
            return {};
        }
        if (used != text.size()) return {};
    }
    return values;
}

// One small heavy neighbour (reference-ao, PNG, a few samples): the bench
// ends, its last line is the fairness line with every figure a number, and
// the neighbour had frames before the light client's run. No timing is
// asserted.
TEST_F(CliGLTest, BenchWithANeighbourEndsWithTheFairnessLine) {
    const auto run = runCommand(
        cli("--bench --frames 60 --size 64 --dataset demo:phantom:32 --max-seconds 20 "
            "--neighbours 1 --heavy-dataset demo:phantom:32 --heavy-size 256 "
            "--heavy-param samples=4 --heavy-param samplesPerFrame=2 --heavy-camera-ms 100"));
    ASSERT_EQ(run.status, 0) << run.output;
    std::string lastLine = run.output.substr(0, run.output.find_last_not_of('\n') + 1);
    lastLine = lastLine.substr(lastLine.find_last_of('\n') + 1);
    EXPECT_EQ(lastLine.rfind("fairness ", 0), 0u) << run.output;
    const auto v = lastLineValues(run.output, "fairness ");
    for (const char* key : {"neighbours", "light_median_ms", "light_p95_ms", "light_max_ms",
                            "alone_median_ms", "ratio", "heavy_fps"})
        EXPECT_EQ(v.count(key), 1u) << key << " missing or not a number in\n" << run.output;
    if (v.size() != 7) return;
    EXPECT_EQ(v.at("neighbours"), 1.0);
    EXPECT_GT(v.at("alone_median_ms"), 0.0);
    EXPECT_GT(v.at("light_median_ms"), 0.0);
    EXPECT_GE(v.at("light_p95_ms"), v.at("light_median_ms"));
    EXPECT_GE(v.at("light_max_ms"), v.at("light_p95_ms"));
    // Frames within the light client's short run depend on the machine's
    // load (the suite runs in parallel); that the neighbour had frames
    // before it does not.
    EXPECT_GE(v.at("heavy_fps"), 0.0) << run.output;
    EXPECT_NE(run.output.find("neighbours: 1 of 1 had frames"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("  heavy 0: frames "), std::string::npos) << run.output;
}

TEST_F(CliGLTest, BenchRefusesTooManyNeighboursAndBadHeavyValues) {
    for (const char* args :
         {"--bench --neighbours 16", "--bench --neighbours -1",
          "--bench --neighbours 1 --heavy-size 0", "--bench --neighbours 1 --heavy-still-quality 9",
          "--bench --neighbours 1 --heavy-param novalue", "--neighbours 1 --script x"}) {
        const auto run = runCommand(cli(args));
        EXPECT_EQ(WEXITSTATUS(run.status), 2) << args << "\n" << run.output;
        // The usage of a cli that has the fairness options.
        EXPECT_NE(run.output.find("--neighbours N"), std::string::npos) << run.output;
    }
}

}  // namespace
}  // namespace obscura
