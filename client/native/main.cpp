// obscura-client: the native client. A GLFW window showing the server's
// frames, with mouse, keyboard and USB 3D-mouse camera control and a
// parameter panel; or, with --headless --script FILE, a command script run
// without a window for automation (docs/native-client.md).
#include <cstdio>
#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "Script.h"
#include "ScriptRunner.h"
#include "ViewerApp.h"

namespace {

namespace native = obscura::native;
namespace p = obscura::protocol;

bool parseSize(const std::string& text, int& width, int& height) {
    const auto x = text.find('x');
    if (x == std::string::npos) return false;
    try {
        width = std::stoi(text.substr(0, x));
        height = std::stoi(text.substr(x + 1));
    } catch (const std::exception&) {
        return false;
    }
    return width > 0 && height > 0 && width <= 8192 && height <= 8192;
}

int runHeadless(const std::string& scriptPath, const native::ScriptOptions& options) {
    std::ifstream in(scriptPath);
    if (!in) {
        std::fprintf(stderr, "obscura-client: cannot read script %s\n", scriptPath.c_str());
        return 1;
    }
    std::stringstream text;
    text << in.rdbuf();
    auto commands = native::parseScript(text.str());
    if (!commands) {
        std::fprintf(stderr, "obscura-client: %s: %s\n", scriptPath.c_str(),
                     commands.error().c_str());
        return 1;
    }
    return native::runScript(*commands, options);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"obscura-client: native viewer for an obscura-server"};
    native::ViewerOptions viewer;
    std::string size = "512x512";
    std::string encoding = "jpeg";
    std::string sixDofMapping;
    bool headless = false;
    std::string script;
    int scriptTimeout = 60;
    bool noPanel = false;
    bool noUsb = false;
    app.add_option("--host", viewer.host, "Server address (127.0.0.1)");
    app.add_option("--port", viewer.port, "Server port (8080)");
    app.add_option("--dataset", viewer.dataset, "Dataset to open (demo:phantom)");
    app.add_option("--size", size, "Image area WIDTHxHEIGHT in pixels (512x512)");
    app.add_option("--encoding", encoding, "Frame encoding: jpeg, png, raw or h264 (jpeg)");
    app.add_option("--jpeg-quality", viewer.quality.jpegQuality, "1..100 (85)")
        ->check(CLI::Range(1, 100));
    app.add_option("--method", viewer.method, "Rendering method (server default)");
    app.add_flag("--no-panel", noPanel, "Start with the parameter panel hidden (F1 toggles)");
    app.add_flag("--no-usb", noUsb, "Do not look for USB 3D mice");
    app.add_option("--sm-sensitivity", viewer.sixDof.sensitivity, "3D mouse sensitivity (1)")
        ->check(CLI::PositiveNumber);
    app.add_option("--sm-dead-zone", viewer.sixDof.deadZone, "3D mouse dead zone, raw units (16)")
        ->check(CLI::Range(0, 300));
    app.add_option("--sm-mapping", sixDofMapping,
                   "3D mouse axes, e.g. azimuth=-rz,elevation=rx,pan_right=tx,pan_up=-tz,zoom=-ty");
    app.add_option("--screenshot-final", viewer.screenshotFile,
                   "Save the window's image area to this PNG once a final frame is shown");
    app.add_option("--screenshot-window", viewer.windowScreenshotFile,
                   "With --screenshot-final: also save the whole window, panel included");
    app.add_flag("--quit-after-screenshot", viewer.quitAfterScreenshot,
                 "Exit after --screenshot-final");
    app.add_option("--timeout", viewer.timeoutSeconds,
                   "With --screenshot-final: fail (exit 2) after this many seconds");
    app.add_flag("--verbose", viewer.verbose, "Log every frame shown");
    app.add_flag("--headless", headless, "No window: run --script and exit");
    app.add_option("--script", script, "Command script for --headless (docs/native-client.md)");
    app.add_option("--script-timeout", scriptTimeout,
                   "Seconds one script command may wait for the server (60)");
    CLI11_PARSE(app, argc, argv);

    if (headless) {
        if (script.empty()) {
            std::fprintf(stderr, "obscura-client: --headless needs --script FILE\n");
            return 1;
        }
        native::ScriptOptions options;
        options.host = viewer.host;
        options.port = viewer.port;
        options.timeoutSeconds = scriptTimeout;
        return runHeadless(script, options);
    }
    if (!script.empty()) {
        std::fprintf(stderr, "obscura-client: --script runs with --headless\n");
        return 1;
    }
    if (!parseSize(size, viewer.width, viewer.height)) {
        std::fprintf(stderr, "obscura-client: --size must be WIDTHxHEIGHT, got '%s'\n",
                     size.c_str());
        return 1;
    }
    auto chosen = p::enumFromString<p::Encoding>(encoding);
    if (!chosen) {
        std::fprintf(stderr, "obscura-client: --encoding is jpeg, png, raw or h264\n");
        return 1;
    }
    viewer.quality.encoding = *chosen;
    if (auto error = native::parseBindings(sixDofMapping, viewer.sixDof)) {
        std::fprintf(stderr, "obscura-client: --sm-mapping: %s\n", error->c_str());
        return 1;
    }
    viewer.panel = !noPanel;
    viewer.usb = !noUsb;
    return native::runViewer(viewer);
}
