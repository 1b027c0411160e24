#pragma once
// The interactive window: GLFW + GL + Dear ImGui. The image area on the left
// is the server's viewport at one framebuffer pixel per frame pixel, the
// parameter panel on the right. Input from mouse, keyboard and a USB 3D mouse
// moves one OrbitCamera; the camera goes to RemoteSession, which owns all
// networking, so this loop never waits on the socket.
#include <cstdint>
#include <string>

#include "SixDofMapping.h"
#include "obscura/protocol/ClientMessages.h"

namespace obscura::native {

struct ViewerOptions {
    std::string host = "127.0.0.1";
    std::uint16_t port = 8080;
    std::string dataset = "demo:phantom";
    int width = 512;  // image area, framebuffer pixels
    int height = 512;
    bool panel = true;
    protocol::SetQuality quality;
    std::string method;  // empty: the server's default
    SixDofSettings sixDof;
    bool usb = true;
    // Saves the window's image area once a final frame of the latest input is
    // on screen (the automated test's readback), then optionally quits.
    std::string screenshotFile;
    std::string windowScreenshotFile;  // the whole window, panel included, at the same moment
    bool quitAfterScreenshot = false;
    int timeoutSeconds = 0;
    bool verbose = false;  // log every frame shown  // > 0: give up (exit 2) after this long
                           // without a screenshot
};

// Returns the process exit status.
int runViewer(const ViewerOptions& options);

}  // namespace obscura::native
