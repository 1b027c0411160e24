#include "ViewerApp.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "ControlPanel.h"
#include "FrameTexture.h"
#include "OrbitCamera.h"
#include "OrientationOverlay.h"
#include "RemoteSession.h"
#include "SpaceMouseInput.h"
#include "StreamDecoder.h"
#include "ViewerStats.h"

namespace obscura::native {
namespace {

namespace p = protocol;
using Clock = std::chrono::steady_clock;

constexpr int PANEL_WIDTH = 340;
constexpr double DEGREES_PER_PIXEL = 0.4;
constexpr double KEY_ORBIT_DEGREES = 5.0;
constexpr double KEY_PAN = 0.05;
constexpr double ZOOM_PER_NOTCH = 0.1;

// Owns GLFW's global state; glfwTerminate also when a later step fails.
struct GlfwLibrary {
    bool ok = glfwInit() == GLFW_TRUE;
    ~GlfwLibrary() {
        if (ok) glfwTerminate();
    }
};

struct WindowDeleter {
    void operator()(GLFWwindow* window) const { glfwDestroyWindow(window); }
};

class Viewer {
  public:
    Viewer(const ViewerOptions& options, GLFWwindow* window)
        : mOptions(options), mWindow(window), mPanel(options.quality), mSixDof(options.sixDof) {
        mPanelVisible = options.panel;
        glfwSetWindowUserPointer(window, this);
        glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int mods) {
            self(w)->onMouseButton(button, action, mods);
        });
        glfwSetCursorPosCallback(
            window, [](GLFWwindow* w, double x, double y) { self(w)->onCursor(x, y); });
        glfwSetScrollCallback(window,
                              [](GLFWwindow* w, double, double y) { self(w)->onScroll(y); });
        glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
            self(w)->onKey(key, action, mods);
        });
        // Installed after ours, ImGui's backend chains to the callbacks above.
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(window, true);
        ImGui_ImplOpenGL3_Init("#version 330 core");

        // Wakes glfwWaitEventsTimeout from the network and USB threads.
        auto wake = [] { glfwPostEmptyEvent(); };
        mSession = std::make_unique<RemoteSession>(options.host, options.port, wake);
        if (options.usb) mSpaceMouse = std::make_unique<SpaceMouseInput>(wake);
    }

    ~Viewer() {
        // Stop the threads that post to GLFW before the window goes.
        mSpaceMouse.reset();
        mSession.reset();
        mTexture = FrameTexture();
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }

    int run() {
        const auto started = Clock::now();
        auto last = Clock::now();
        while (!glfwWindowShouldClose(mWindow)) {
            // Poll faster while something moves the camera continuously.
            const bool moving = mSpaceMouseMoving || mDragButton >= 0;
            glfwWaitEventsTimeout(moving ? 1.0 / 60.0 : 0.05);
            const auto now = Clock::now();
            const double dt = std::chrono::duration<double>(now - last).count();
            last = now;
            step(now, dt);
            if (mOptions.timeoutSeconds > 0 && !mScreenshotTaken &&
                now - started > std::chrono::seconds(mOptions.timeoutSeconds)) {
                std::fprintf(stderr, "obscura-client: no final frame within %d s (%s)\n",
                             mOptions.timeoutSeconds, mSession->view().status.c_str());
                return 2;
            }
        }
        return mExitCode;
    }

  private:
    static Viewer* self(GLFWwindow* window) {
        return static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    }

    PixelRect imageArea() const {
        int width = 0;
        int height = 0;
        glfwGetFramebufferSize(mWindow, &width, &height);
        const int panel = mPanelVisible ? PANEL_WIDTH : 0;
        return {0, 0, std::max(1, width - panel), std::max(1, height)};
    }

    void moveCamera(const CameraMotion& motion) {
        mCamera.apply(motion);
        mCameraDirty = true;
    }

    void onMouseButton(int button, int action, int mods) {
        if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
        if (action == GLFW_PRESS) {
            // The drag starts where the last motion event left the cursor.
            mDragButton = button;
            mDragPan = button != GLFW_MOUSE_BUTTON_LEFT || (mods & GLFW_MOD_SHIFT);
        } else if (button == mDragButton) {
            mDragButton = -1;
        }
    }

    void onCursor(double x, double y) {
        const double dx = x - mCursorX;
        const double dy = y - mCursorY;
        mCursorX = x;
        mCursorY = y;
        if (mDragButton < 0) return;
        CameraMotion motion;
        if (mDragPan) {
            // Grab the image: the content follows the cursor.
            const double pixels = std::max(1, imageArea().height);
            motion.panRight = -dx / pixels;
            motion.panUp = dy / pixels;
        } else {
            motion.azimuthDegrees = -dx * DEGREES_PER_PIXEL;
            motion.elevationDegrees = dy * DEGREES_PER_PIXEL;
        }
        moveCamera(motion);
    }

    void onScroll(double notches) {
        if (ImGui::GetIO().WantCaptureMouse) return;
        CameraMotion motion;
        motion.zoomIn = notches * ZOOM_PER_NOTCH;
        moveCamera(motion);
    }

    void onKey(int key, int action, int mods) {
        if (action == GLFW_RELEASE || ImGui::GetIO().WantCaptureKeyboard) return;
        const bool shift = (mods & GLFW_MOD_SHIFT) != 0;
        CameraMotion motion;
        switch (key) {
            case GLFW_KEY_ESCAPE:
            case GLFW_KEY_Q:
                glfwSetWindowShouldClose(mWindow, GLFW_TRUE);
                return;
            case GLFW_KEY_R:
            case GLFW_KEY_HOME:
                mCamera.reset();
                mCameraDirty = true;
                return;
            case GLFW_KEY_S:
                requestScreenshot();
                return;
            case GLFW_KEY_P:
                toggleProjection();
                return;
            case GLFW_KEY_F1:
            case GLFW_KEY_TAB:
                mPanelVisible = !mPanelVisible;
                return;
            case GLFW_KEY_LEFT:
                (shift ? motion.panRight : motion.azimuthDegrees) =
                    shift ? -KEY_PAN : KEY_ORBIT_DEGREES;
                break;
            case GLFW_KEY_RIGHT:
                (shift ? motion.panRight : motion.azimuthDegrees) =
                    shift ? KEY_PAN : -KEY_ORBIT_DEGREES;
                break;
            case GLFW_KEY_UP:
                (shift ? motion.panUp : motion.elevationDegrees) =
                    shift ? KEY_PAN : KEY_ORBIT_DEGREES;
                break;
            case GLFW_KEY_DOWN:
                (shift ? motion.panUp : motion.elevationDegrees) =
                    shift ? -KEY_PAN : -KEY_ORBIT_DEGREES;
                break;
            case GLFW_KEY_EQUAL:
            case GLFW_KEY_KP_ADD:
            case GLFW_KEY_PAGE_UP:
                motion.zoomIn = 2.0 * ZOOM_PER_NOTCH;
                break;
            case GLFW_KEY_MINUS:
            case GLFW_KEY_KP_SUBTRACT:
            case GLFW_KEY_PAGE_DOWN:
                motion.zoomIn = -2.0 * ZOOM_PER_NOTCH;
                break;
            default:
                return;
        }
        moveCamera(motion);
    }

    void toggleProjection() {
        mCamera.projection = mCamera.projection == p::Projection::Perspective
                                 ? p::Projection::Orthographic
                                 : p::Projection::Perspective;
        mCameraDirty = true;
    }

    void requestScreenshot() { mSession->send(p::Screenshot{}); }

    // Sends what the window's state implies once connected: viewport,
    // quality, method, dataset; afterwards only changes.
    void syncSession(const SessionView& view) {
        if (view.state != ConnectionState::Connected) return;
        const PixelRect area = imageArea();
        if (area.width != mSentViewportWidth || area.height != mSentViewportHeight) {
            mSession->send(p::SetViewport{0, static_cast<std::uint32_t>(area.width),
                                          static_cast<std::uint32_t>(area.height)});
            mSentViewportWidth = area.width;
            mSentViewportHeight = area.height;
        }
        if (!mStarted) {
            mStarted = true;
            const p::Encoding wanted = mPanel.quality().encoding;
            const p::Encoding usable = usableEncoding(wanted, view.welcome->capabilities.encodings);
            if (usable != wanted) {
                std::fprintf(stderr, "obscura-client: %s is not possible here, using %s\n",
                             std::string(p::toString(wanted)).c_str(),
                             std::string(p::toString(usable)).c_str());
                mPanel.setEncoding(usable);
            }
            mSession->send(mPanel.quality());
            if (!mOptions.method.empty()) mSession->send(p::SetMethod{0, mOptions.method, {}});
            mSession->send(p::OpenDataset{0, mOptions.dataset});
        }
        if (view.datasetGeneration != mDatasetGeneration && view.dataset) {
            // The server re-homes its camera on open; mirror it, keep projection.
            mDatasetGeneration = view.datasetGeneration;
            const auto projection = mCamera.projection;
            mCamera = OrbitCamera::home(*view.dataset);
            mCamera.projection = projection;
            mCameraDirty = true;
            mCameraSent = false;
        }
        if (mCameraDirty && mDatasetGeneration != 0) {
            mSession->setCamera(mCamera.toMessage());
            mCameraDirty = false;
            mCameraSent = true;
        }
    }

    void pollSpaceMouse(double dt) {
        mSpaceMouseMoving = false;
        if (!mSpaceMouse) return;
        const SixDofState state = mSpaceMouse->state();
        const CameraMotion motion = mapSixDof(state, mSixDof, std::min(dt, 0.1));
        if (motion.any()) {
            moveCamera(motion);
            mSpaceMouseMoving = true;
        }
        // Button 1 resets the view, button 2 takes a screenshot (on press).
        const std::uint32_t pressed = state.buttons & ~mSpaceMouseButtons;
        if (pressed & 1u) {
            mCamera.reset();
            mCameraDirty = true;
        }
        if (pressed & 2u) requestScreenshot();
        mSpaceMouseButtons = state.buttons;
    }

    void showFrame(DisplayFrame frame, Clock::time_point now) {
        mTexture.upload(frame.image);
        mStats.frameShown(frame.header, frame.payloadBytes, frame.decodeMs, frame.codec, now);
        if (frame.inputSentAt)
            mStats.latencyMeasured(
                std::chrono::duration<double, std::milli>(now - *frame.inputSentAt).count());
        mSession->frameShown(frame);
        if (frame.header.flags & p::FRAME_SCREENSHOT) {
            const std::string path =
                "obscura-screenshot-" + std::to_string(++mScreenshotCount) + ".png";
            auto written = writePng(path, frame.image);
            std::fprintf(stderr, "obscura-client: %s\n",
                         written ? ("lossless screenshot saved to " + path).c_str()
                                 : written.error().c_str());
        }
        // Final, and nothing queued since it arrived: it shows the latest state.
        mShownFinalOfLatest = frame.current && (frame.header.flags & p::FRAME_FINAL) != 0 &&
                              frame.queuedInputs == mSession->queuedInputs() && mCameraSent;
        mShownFrameId = frame.header.frameId;
        mShownChecksum = (frame.header.flags & p::FRAME_CHECKSUM)
                             ? std::optional<std::uint32_t>(frame.header.checksum)
                             : std::nullopt;
        mShownWidth = static_cast<int>(frame.header.width);
        mShownHeight = static_cast<int>(frame.header.height);
        if (mOptions.verbose)
            std::fprintf(stderr,
                         "obscura-client: frame %u input_seq %u %ux%u flags 0x%x checksum "
                         "0x%08x current %d "
                         "queued %llu/%llu, image area %dx%d, codec %s decode %.2f ms\n",
                         frame.header.frameId, frame.header.inputSeq, frame.header.width,
                         frame.header.height, frame.header.flags, frame.header.checksum,
                         frame.current ? 1 : 0, static_cast<unsigned long long>(frame.queuedInputs),
                         static_cast<unsigned long long>(mSession->queuedInputs()),
                         imageArea().width, imageArea().height, frame.codec.c_str(),
                         frame.decodeMs);
    }

    void step(Clock::time_point now, double dt) {
        pollSpaceMouse(dt);
        const SessionView view = mSession->view();
        syncSession(view);
        if (auto frame = mSession->takeFrame()) showFrame(std::move(*frame), now);

        int fbWidth = 0;
        int fbHeight = 0;
        glfwGetFramebufferSize(mWindow, &fbWidth, &fbHeight);
        const PixelRect area = imageArea();
        clearWindow(fbWidth, fbHeight);
        mTexture.draw(area, fbHeight);
        maybeSaveWindowScreenshot(area, fbHeight);

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        drawOrientation(view, area);
        if (mPanelVisible) {
            const std::string sixDofStatus =
                mSpaceMouse ? mSpaceMouse->status() : std::string("USB input off (--no-usb)");
            const PanelActions actions =
                mPanel.draw(view, mStats, sixDofStatus, mSixDof, static_cast<float>(area.width),
                            static_cast<float>(PANEL_WIDTH), static_cast<float>(fbHeight),
                            [this](p::ClientMessage m) { mSession->send(std::move(m)); });
            if (actions.resetView) {
                mCamera.reset();
                mCameraDirty = true;
            }
            if (actions.screenshot) requestScreenshot();
            if (actions.toggleProjection) toggleProjection();
        }
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (mSaveWholeWindow) {
            mSaveWholeWindow = false;
            auto written = writePng(mOptions.windowScreenshotFile,
                                    readWindowPixels({0, 0, fbWidth, fbHeight}, fbHeight));
            if (!written) std::fprintf(stderr, "obscura-client: %s\n", written.error().c_str());
        }
        glfwSwapBuffers(mWindow);
    }

    // The orientation cube and edge labels over the image (not in the
    // screenshot readback, which is taken before ImGui draws).
    void drawOrientation(const SessionView& view, const PixelRect& area) {
        if (!view.dataset) return;
        const Mat3d patientToWorld = view.patientToWorld.value_or(IDENTITY3);
        const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
        const float sx = scale.x > 0.0f ? scale.x : 1.0f;
        const float sy = scale.y > 0.0f ? scale.y : 1.0f;
        drawOrientationOverlay(*ImGui::GetBackgroundDrawList(), static_cast<float>(area.x) / sx,
                               static_cast<float>(area.y) / sy, static_cast<float>(area.width) / sx,
                               static_cast<float>(area.height) / sy,
                               screenFromPatient(orbitBasis(mCamera.orbit()), patientToWorld));
    }

    // The readback happens after the image is drawn and before the panel,
    // so it holds exactly the image area as the window shows it.
    void maybeSaveWindowScreenshot(const PixelRect& area, int fbHeight) {
        if (mOptions.screenshotFile.empty() || mScreenshotTaken || !mShownFinalOfLatest) return;
        if (mShownWidth != area.width || mShownHeight != area.height) return;
        const RgbaImage pixels = readWindowPixels(area, fbHeight);
        auto written = writePng(mOptions.screenshotFile, pixels);
        if (!written) {
            std::fprintf(stderr, "obscura-client: %s\n", written.error().c_str());
            mExitCode = 1;
        } else {
            // The frame's pixel checksum lets a test prove the window shows
            // exactly the server's pixels.
            char checksum[32] = "none";
            if (mShownChecksum) std::snprintf(checksum, sizeof checksum, "0x%08x", *mShownChecksum);
            std::printf("window screenshot (%dx%d) of frame %u (checksum %s) saved to %s\n",
                        area.width, area.height, mShownFrameId, checksum,
                        mOptions.screenshotFile.c_str());
            std::fflush(stdout);
        }
        mScreenshotTaken = true;
        mSaveWholeWindow = !mOptions.windowScreenshotFile.empty();
        if (mOptions.quitAfterScreenshot) glfwSetWindowShouldClose(mWindow, GLFW_TRUE);
    }

    const ViewerOptions mOptions;
    GLFWwindow* mWindow;
    ControlPanel mPanel;
    SixDofSettings mSixDof;
    std::unique_ptr<RemoteSession> mSession;
    std::unique_ptr<SpaceMouseInput> mSpaceMouse;
    FrameTexture mTexture;
    ViewerStats mStats;
    OrbitCamera mCamera;
    bool mCameraDirty = false;
    bool mCameraSent = false;  // since the dataset opened
    bool mPanelVisible = true;
    bool mStarted = false;
    std::uint32_t mDatasetGeneration = 0;
    int mSentViewportWidth = 0;
    int mSentViewportHeight = 0;
    int mDragButton = -1;
    bool mDragPan = false;
    double mCursorX = 0.0;
    double mCursorY = 0.0;
    bool mSpaceMouseMoving = false;
    std::uint32_t mSpaceMouseButtons = 0;
    bool mShownFinalOfLatest = false;
    std::uint32_t mShownFrameId = 0;
    std::optional<std::uint32_t> mShownChecksum;
    int mShownWidth = 0;
    int mShownHeight = 0;
    bool mScreenshotTaken = false;
    bool mSaveWholeWindow = false;
    int mScreenshotCount = 0;
    int mExitCode = 0;
};

}  // namespace

int runViewer(const ViewerOptions& options) {
    glfwSetErrorCallback([](int code, const char* description) {
        std::fprintf(stderr, "obscura-client: GLFW error %d: %s\n", code, description);
    });
    GlfwLibrary glfw;
    if (!glfw.ok) {
        std::fprintf(stderr, "obscura-client: no display (glfwInit failed); use --headless\n");
        return 1;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    // Framebuffer pixels = window pixels so the image area maps 1:1.
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_FALSE);
    const int width = options.width + (options.panel ? PANEL_WIDTH : 0);
    std::unique_ptr<GLFWwindow, WindowDeleter> window(
        glfwCreateWindow(width, options.height, "Obscura", nullptr, nullptr));
    if (!window) {
        std::fprintf(stderr, "obscura-client: cannot create an OpenGL 3.3 window\n");
        return 1;
    }
    glfwMakeContextCurrent(window.get());
    glfwSwapInterval(1);
    int exitCode = 0;
    {
        Viewer viewer(options, window.get());
        exitCode = viewer.run();
    }
    return exitCode;
}

}  // namespace obscura::native
