// obscura-client end to end against a real obscura-server on loopback:
// the window under Xvfb shows the server's frame (its readback matches a
// lossless screenshot of the same state taken over the protocol), and the
// headless script mode writes decodable frames. GL on llvmpipe: the server
// via EGL, the window via GLX on Xvfb.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include "FrameImage.h"
#include "OrbitCamera.h"
#include "ServerProcess.h"
#include "StreamDecoder.h"
#include "obscura/client/Client.h"
#include "obscura/protocol/Crc32.h"

// Last: Xlib defines macros (ClientMessage, Status, ...) that clash with
// the protocol's names.
#include <X11/Xlib.h>
#include <X11/keysym.h>

namespace obscura::native {
namespace {

namespace fs = std::filesystem;
namespace p = protocol;
using namespace std::chrono_literals;

constexpr int SKIPPED = 77;  // SKIP_RETURN_CODE in Tests.cmake
constexpr const char* DATASET = "demo:phantom:32";
constexpr int SIZE = 128;

bool onPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "");
    for (std::string dir; std::getline(dirs, dir, ':');)
        if (::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
    return false;
}

// A child process with its output in a log file; killed if still running
// when destroyed.
class Child {
  public:
    Child(std::vector<std::string> args, const std::string& log,
          std::vector<std::string> env = {}) {
        mPid = ::fork();
        if (mPid == 0) {
            for (auto& e : env) ::putenv(e.data());
            const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (out >= 0) {
                ::dup2(out, 1);
                ::dup2(out, 2);
            }
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execvp(argv[0], argv.data());
            ::_exit(127);
        }
    }
    ~Child() {
        if (mPid > 0) {
            ::kill(mPid, SIGTERM);
            wait(5s);
        }
        if (mPid > 0) {
            ::kill(mPid, SIGKILL);
            ::waitpid(mPid, nullptr, 0);
        }
    }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    // The exit status, or -1 if it did not end in time.
    int wait(std::chrono::milliseconds timeout) {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (mPid > 0) {
            int status = 0;
            if (::waitpid(mPid, &status, WNOHANG) == mPid) {
                mPid = -1;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            if (std::chrono::steady_clock::now() > deadline) return -1;
            std::this_thread::sleep_for(20ms);
        }
        return -1;
    }

  private:
    pid_t mPid = -1;
};

// Xvfb on a display it picks itself (-displayfd), so parallel tests and a
// desktop session never collide.
class Xvfb {
  public:
    explicit Xvfb(const std::string& log) {
        int fds[2];
        if (::pipe(fds) != 0) return;
        mPid = ::fork();
        if (mPid == 0) {
            ::close(fds[0]);
            const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (out >= 0) {
                ::dup2(out, 1);
                ::dup2(out, 2);
            }
            const std::string fd = std::to_string(fds[1]);
            ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "640x480x24",
                     "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
            ::_exit(127);
        }
        ::close(fds[1]);
        pollfd pfd{fds[0], POLLIN, 0};
        std::string number;
        while (::poll(&pfd, 1, 15000) > 0) {
            char c = 0;
            if (::read(fds[0], &c, 1) != 1 || c == '\n') break;
            number += c;
        }
        ::close(fds[0]);
        if (!number.empty()) mDisplay = ":" + number;
    }
    ~Xvfb() {
        if (mPid > 0) {
            ::kill(mPid, SIGTERM);
            ::waitpid(mPid, nullptr, 0);
        }
    }
    const std::string& display() const { return mDisplay; }

  private:
    pid_t mPid = -1;
    std::string mDisplay;
};

fs::path workDir(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("obscura-native-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

p::Expected<RgbaImage, std::string> readPng(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::string("cannot open ") + path.string();
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
    return decodePng(bytes);
}

// Pixels clearly brighter than the dark background.
int litPixels(const RgbaImage& image) {
    int lit = 0;
    for (std::size_t i = 0; i + 3 < image.rgba.size(); i += 4)
        if (image.rgba[i] + image.rgba[i + 1] + image.rgba[i + 2] > 60) ++lit;
    return lit;
}

struct Difference {
    int maxChannel = 0;
    double meanAbs = 0.0;
    double psnr = 0.0;  // dB, infinite for identical images
};

// Over RGB only: the window has no alpha channel to read back.
Difference compareRgb(const RgbaImage& a, const RgbaImage& b) {
    Difference d;
    long long sum = 0;
    double squares = 0.0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        if (i % 4 == 3) continue;
        const int diff = std::abs(int(a.rgba[i]) - int(b.rgba[i]));
        d.maxChannel = std::max(d.maxChannel, diff);
        sum += diff;
        squares += double(diff) * diff;
    }
    const double samples = static_cast<double>(a.rgba.size()) * 0.75;
    d.meanAbs = static_cast<double>(sum) / samples;
    d.psnr = squares == 0.0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / (squares / samples));
    return d;
}

// The server's own lossless picture of the state the window sets up: same
// dataset, viewport and home camera, taken as a PNG screenshot whose pixel
// checksum decodeFrameImage verifies.
p::Expected<RgbaImage, std::string> referenceScreenshot(std::uint16_t port) {
    client::Client c;
    if (auto connected = c.connect("127.0.0.1", port, "/ws"); !connected) return connected.error();
    if (auto welcome = c.handshake(); !welcome) return welcome.error().message;
    p::SetQuality quality;
    quality.encoding = p::Encoding::Png;
    c.send(p::SetViewport{0, SIZE, SIZE});
    c.send(quality);
    c.send(p::OpenDataset{0, DATASET});
    auto opened = c.waitMessage("dataset_opened", 60s);
    if (!opened) return std::string("no dataset_opened");
    c.send(OrbitCamera::home(std::get<p::DatasetOpened>(*opened).dataset).toMessage());
    const std::uint32_t seq = c.send(p::Screenshot{});
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = c.waitFrame(60s);
        if (!frame) break;
        c.send(p::FrameAck{0, frame->header.frameId});
        if ((frame->header.flags & p::FRAME_SCREENSHOT) && frame->header.inputSeq >= seq) {
            if (!(frame->header.flags & p::FRAME_CHECKSUM)) return std::string("no checksum");
            return decodeFrameImage(frame->header, frame->payload);
        }
    }
    return std::string("no screenshot frame");
}

class NativeClientGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        server = std::make_unique<test::ServerProcess>();
        ASSERT_TRUE(server->ok()) << "obscura-server did not start";
    }
    // Window tests need Xvfb; without it they are skipped (CTest
    // SKIP_RETURN_CODE), after stopping the server std::exit would orphan.
    void skipWithoutXvfb() {
        if (onPath("Xvfb")) return;
        server.reset();
        std::fprintf(stderr, "Xvfb not installed: window test skipped\n");
        std::exit(SKIPPED);
    }
    std::unique_ptr<test::ServerProcess> server;
};

struct WindowShot {
    RgbaImage image;
    std::string log;  // the client's output
};

// Runs the window on Xvfb until it has saved its image area; returns it.
WindowShot windowScreenshot(std::uint16_t port, const std::string& encoding, const fs::path& dir) {
    Xvfb xvfb((dir / "xvfb.log").string());
    EXPECT_FALSE(xvfb.display().empty()) << readFile(dir / "xvfb.log");
    if (xvfb.display().empty()) return {};
    const fs::path shot = dir / ("window-" + encoding + ".png");
    const fs::path log = dir / ("client-" + encoding + ".log");
    Child client({OBSCURA_CLIENT_BINARY, "--port", std::to_string(port), "--dataset", DATASET,
                  "--size", std::to_string(SIZE) + "x" + std::to_string(SIZE), "--encoding",
                  encoding, "--no-usb", "--verbose", "--screenshot-final", shot.string(),
                  "--quit-after-screenshot", "--timeout", "60"},
                 log.string(), {"DISPLAY=" + xvfb.display()});
    const int status = client.wait(90s);
    EXPECT_EQ(status, 0) << readFile(log);
    auto image = readPng(shot);
    EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error()) << "\n" << readFile(log);
    return {image.ok() ? *image : RgbaImage{}, readFile(log)};
}

// The checksum the client reports for the frame on screen at the readback.
std::optional<std::uint32_t> shownChecksum(const std::string& log) {
    const std::string key = "(checksum 0x";
    const auto at = log.find(key);
    if (at == std::string::npos) return std::nullopt;
    return static_cast<std::uint32_t>(std::stoul(log.substr(at + key.size(), 8), nullptr, 16));
}

// Two renders of one state differ slightly: the server jitters ray offsets per
// frame (shaders/raycast.frag). Hence two checks: the window against the very
// frame it shows, exactly (the server's pixel checksum over the readback), and
// against an independent lossless render of the same state, within the
// jitter (measured here: PSNR about 41 dB, mean under 1 level).
TEST_F(NativeClientGLTest, WindowShowsTheServersFrameExactlyWithPng) {
    skipWithoutXvfb();
    const fs::path dir = workDir("window-png");
    const WindowShot window = windowScreenshot(server->port(), "png", dir);
    ASSERT_EQ(window.image.width, SIZE);
    ASSERT_EQ(window.image.height, SIZE);
    const auto checksum = shownChecksum(window.log);
    ASSERT_TRUE(checksum.has_value()) << window.log;
    // The readback's alpha is 255 (the window has none), as are the
    // server's frames, so the CRC covers exactly what is on screen.
    EXPECT_EQ(p::crc32(window.image.rgba), *checksum)
        << "the window does not show the server's pixels exactly";

    auto reference = referenceScreenshot(server->port());
    ASSERT_TRUE(reference.ok()) << reference.error();
    ASSERT_EQ(reference->width, SIZE);
    // Not a blank window compared with a blank frame.
    EXPECT_GT(litPixels(*reference), SIZE * SIZE / 20);
    const Difference d = compareRgb(window.image, *reference);
    EXPECT_GE(d.psnr, 35.0) << "mean " << d.meanAbs << " max " << d.maxChannel;
    EXPECT_LE(d.meanAbs, 1.5);
    fs::remove_all(dir);
}

TEST_F(NativeClientGLTest, WindowShowsTheServersFrameWithinJpegError) {
    skipWithoutXvfb();
    const fs::path dir = workDir("window-jpeg");
    const WindowShot window = windowScreenshot(server->port(), "jpeg", dir);
    ASSERT_EQ(window.image.width, SIZE);
    // JPEG frames carry no checksum.
    EXPECT_FALSE(shownChecksum(window.log).has_value()) << window.log;
    auto reference = referenceScreenshot(server->port());
    ASSERT_TRUE(reference.ok()) << reference.error();
    EXPECT_GT(litPixels(window.image), SIZE * SIZE / 20);
    const Difference d = compareRgb(window.image, *reference);
    // JPEG quality 85 plus the render jitter.
    EXPECT_GE(d.psnr, 30.0) << "mean " << d.meanAbs << " max " << d.maxChannel;
    EXPECT_LE(d.meanAbs, 3.0);
    fs::remove_all(dir);
}

// --encoding h264: the window lists h264 in its hello, shows the interactive
// frames decoded by libavcodec, then the lossless still, exactly.
TEST_F(NativeClientGLTest, WindowShowsH264FramesThenTheLosslessStill) {
    skipWithoutXvfb();
    const fs::path dir = workDir("window-h264");
    const WindowShot window = windowScreenshot(server->port(), "h264", dir);
    ASSERT_EQ(window.image.width, SIZE);
    EXPECT_EQ(window.log.find("is not possible here"), std::string::npos) << window.log;
    EXPECT_NE(window.log.find("codec h264 (libavcodec)"), std::string::npos)
        << "no h264 frame shown:\n"
        << window.log;
    const auto checksum = shownChecksum(window.log);
    ASSERT_TRUE(checksum.has_value()) << window.log;
    EXPECT_EQ(p::crc32(window.image.rgba), *checksum) << "the still after the video frames";
    fs::remove_all(dir);
}

// One "frame ..." line of the client's --verbose log.
struct ShownFrame {
    unsigned id = 0;
    unsigned inputSeq = 0;
    unsigned flags = 0;
    unsigned checksum = 0;
    int current = 0;
};

std::vector<ShownFrame> shownFrames(const std::string& log) {
    std::vector<ShownFrame> frames;
    std::stringstream lines(log);
    for (std::string line; std::getline(lines, line);) {
        ShownFrame f;
        unsigned width = 0;
        unsigned height = 0;
        if (std::sscanf(line.c_str(),
                        "obscura-client: frame %u input_seq %u %ux%u flags 0x%x checksum 0x%x "
                        "current %d",
                        &f.id, &f.inputSeq, &width, &height, &f.flags, &f.checksum,
                        &f.current) == 7)
            frames.push_back(f);
    }
    return frames;
}

template <typename Predicate>
bool waitFor(Predicate predicate, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (predicate()) return true;
        std::this_thread::sleep_for(50ms);
    }
    return predicate();
}

// The top-level window with this title (no window manager runs on Xvfb).
Window findWindow(Display* display, Window parent, const std::string& title) {
    Window root = 0;
    Window ignored = 0;
    Window* children = nullptr;
    unsigned count = 0;
    if (XQueryTree(display, parent, &root, &ignored, &children, &count) == 0) return 0;
    Window found = 0;
    for (unsigned i = 0; i < count && found == 0; ++i) {
        char* name = nullptr;
        if (XFetchName(display, children[i], &name) != 0 && name != nullptr) {
            if (title == name) found = children[i];
            XFree(name);
        }
        if (found == 0) found = findWindow(display, children[i], title);
    }
    if (children != nullptr) XFree(children);
    return found;
}

// Input events as the X server would deliver them to the client's window.
class XInput {
  public:
    XInput(Display* display, Window window) : mDisplay(display), mWindow(window) {}
    void motion(int x, int y, unsigned state) {
        XEvent e{};
        e.xmotion.type = MotionNotify;
        fill(e.xmotion, x, y, state);
        send(e, PointerMotionMask);
    }
    void button(bool press, int x, int y) {
        XEvent e{};
        e.xbutton.type = press ? ButtonPress : ButtonRelease;
        fill(e.xbutton, x, y, press ? 0u : unsigned(Button1Mask));
        e.xbutton.button = Button1;
        send(e, press ? ButtonPressMask : ButtonReleaseMask);
    }
    // A press only: the client may act on it (quit) before a release arrives.
    void keyPress(KeySym symbol) {
        XEvent e{};
        e.xkey.type = KeyPress;
        fill(e.xkey, 10, 10, 0);
        e.xkey.keycode = XKeysymToKeycode(mDisplay, symbol);
        send(e, KeyPressMask);
    }

  private:
    template <typename Event>
    void fill(Event& e, int x, int y, unsigned state) {
        e.display = mDisplay;
        e.window = mWindow;
        e.root = DefaultRootWindow(mDisplay);
        e.time = CurrentTime;
        e.x = e.x_root = x;
        e.y = e.y_root = y;
        e.state = state;
        e.same_screen = True;
    }
    void send(XEvent& e, long mask) {
        XSendEvent(mDisplay, mWindow, True, mask, &e);
        XFlush(mDisplay);
        std::this_thread::sleep_for(20ms);
    }
    Display* mDisplay;
    Window mWindow;
};

TEST_F(NativeClientGLTest, WindowMouseDragAndKeysDriveTheCamera) {
    skipWithoutXvfb();
    const fs::path dir = workDir("window-input");
    Xvfb xvfb((dir / "xvfb.log").string());
    ASSERT_FALSE(xvfb.display().empty()) << readFile(dir / "xvfb.log");
    const fs::path log = dir / "client.log";
    Child client({OBSCURA_CLIENT_BINARY, "--port", std::to_string(server->port()), "--dataset",
                  DATASET, "--size", "128x128", "--encoding", "png", "--no-usb", "--verbose",
                  "--screenshot-final", (dir / "first.png").string()},
                 log.string(), {"DISPLAY=" + xvfb.display()});
    // The first final frame of the home view is on screen.
    ASSERT_TRUE(
        waitFor([&] { return readFile(log).find("window screenshot") != std::string::npos; }, 60s))
        << readFile(log);
    const auto before = shownFrames(readFile(log));
    ASSERT_FALSE(before.empty());
    const ShownFrame home = before.back();

    // Xlib's default handler exits the process on any error; report instead.
    XSetErrorHandler([](Display*, XErrorEvent* error) {
        ADD_FAILURE() << "X error " << int(error->error_code);
        return 0;
    });
    Display* display = XOpenDisplay(xvfb.display().c_str());
    ASSERT_NE(display, nullptr);
    const Window window = findWindow(display, DefaultRootWindow(display), "Obscura");
    ASSERT_NE(window, 0u);
    XInput input(display, window);
    // A left drag across the image: orbit.
    input.motion(40, 64, 0);
    input.button(true, 40, 64);
    for (int x = 50; x <= 100; x += 10) input.motion(x, 64, Button1Mask);
    input.button(false, 100, 64);
    // Interactive frames (rendered only for new input) and then a final
    // frame of the latest input with other pixels: the camera moved.
    const auto moved = [&] {
        bool interactive = false;
        for (const ShownFrame& f : shownFrames(readFile(log))) {
            if (f.inputSeq <= home.inputSeq) continue;
            interactive |= (f.flags & 1u) != 0;
            if (interactive && (f.flags & 2u) && f.current && f.checksum != home.checksum)
                return true;
        }
        return false;
    };
    EXPECT_TRUE(waitFor(moved, 60s)) << readFile(log);
    // Q quits cleanly.
    input.keyPress(XK_q);
    EXPECT_EQ(client.wait(30s), 0) << readFile(log);
    XCloseDisplay(display);
    fs::remove_all(dir);
}

int runHeadless(const fs::path& dir, const std::string& script, std::uint16_t port) {
    const fs::path file = dir / "session.script";
    std::ofstream(file) << script;
    Child client({OBSCURA_CLIENT_BINARY, "--headless", "--script", file.string(), "--port",
                  std::to_string(port), "--script-timeout", "90"},
                 (dir / "client.log").string());
    return client.wait(200s);
}

TEST_F(NativeClientGLTest, HeadlessScriptSavesDecodableFrames) {
    const fs::path dir = workDir("headless");
    const std::string script = "open " + std::string(DATASET) +
                               "\n"
                               "viewport 96 80\n"
                               "quality encoding=jpeg jpeg_quality=90\n"
                               "wait_final\n"
                               "save " +
                               (dir / "home.png").string() +
                               "\n"
                               "orbit 60 0\n"
                               "zoom 1.5\n"
                               "wait_final\n"
                               "save " +
                               (dir / "turned.png").string() +
                               "\n"
                               "screenshot " +
                               (dir / "lossless.png").string() +
                               "\n"
                               "stats\n";
    ASSERT_EQ(runHeadless(dir, script, server->port()), 0) << readFile(dir / "client.log");
    for (const char* name : {"home.png", "turned.png", "lossless.png"}) {
        auto image = readPng(dir / name);
        ASSERT_TRUE(image.ok()) << name << ": " << image.error();
        EXPECT_EQ(image->width, 96) << name;
        EXPECT_EQ(image->height, 80) << name;
        EXPECT_GT(litPixels(*image), 96 * 80 / 20) << name;
    }
    // The camera commands reached the server: the turned view differs.
    const Difference moved = compareRgb(*readPng(dir / "home.png"), *readPng(dir / "turned.png"));
    EXPECT_GT(moved.meanAbs, 2.0);
    const std::string log = readFile(dir / "client.log");
    EXPECT_NE(log.find("checksum verified"), std::string::npos) << log;
    EXPECT_NE(log.find("stats: fps"), std::string::npos) << log;
    fs::remove_all(dir);
}

TEST_F(NativeClientGLTest, HeadlessScriptFailsOnAServerError) {
    const fs::path dir = workDir("headless-error");
    const int status = runHeadless(dir, "open demo:no-such-volume\nwait_final\n", server->port());
    EXPECT_EQ(status, 1);
    const std::string log = readFile(dir / "client.log");
    EXPECT_NE(log.find("script line 1"), std::string::npos) << log;
    EXPECT_NE(log.find("not_found"), std::string::npos) << log;
    fs::remove_all(dir);
}

// `tf NAME` applies one of the server's presets (list_presets): the client
// has none of its own, so an unknown name fails naming what the server offers.
TEST_F(NativeClientGLTest, HeadlessScriptTakesTheServersPresets) {
    const fs::path dir = workDir("headless-presets");
    const std::string script = "open " + std::string(DATASET) +
                               "\nviewport 64 64\ntf grey-ramp\nwait_final\n"
                               "tf no-such-preset\n";
    EXPECT_EQ(runHeadless(dir, script, server->port()), 1);
    const std::string log = readFile(dir / "client.log");
    EXPECT_NE(log.find("script line 5 (tf): unknown TF preset 'no-such-preset'; the server "
                       "offers: ct-skin-bone, ct-bone"),
              std::string::npos)
        << log;
    EXPECT_EQ(log.find("script line 3 (tf)"), std::string::npos) << "grey-ramp refused:\n" << log;
    fs::remove_all(dir);
}

// The same orbit as h264 and as raw frames (one session each, same inputs in
// the same order): the client decodes the h264 stream itself, in order, and
// each saved interactive frame matches the raw render of that state within
// the video coder's loss. Measured here at 128x128: PSNR 36.6-37.2 dB, mean
// 1.3 levels, max 51 (the raw frames' own jitter included).
std::string orbitScript(const fs::path& dir, const std::string& encoding) {
    std::string script = "viewport " + std::to_string(SIZE) + " " + std::to_string(SIZE) +
                         "\nquality encoding=" + encoding + " interactive_scale=1\nopen " +
                         DATASET + "\n";
    for (int step = 0; step < 4; ++step)
        script += "orbit 15 0\nwait_frame\nsave " +
                  (dir / (encoding + "-" + std::to_string(step) + ".png")).string() + "\n";
    return script + "stats\n";
}

TEST_F(NativeClientGLTest, HeadlessScriptDecodesH264WithinItsErrorOfTheRawRender) {
    const fs::path dir = workDir("headless-h264");
    const fs::path rawDir = dir / "raw";
    const fs::path videoDir = dir / "video";
    fs::create_directories(rawDir);
    fs::create_directories(videoDir);
    ASSERT_EQ(runHeadless(rawDir, orbitScript(dir, "raw"), server->port()), 0)
        << readFile(rawDir / "client.log");
    ASSERT_EQ(runHeadless(videoDir, orbitScript(dir, "h264"), server->port()), 0)
        << readFile(videoDir / "client.log");
    const std::string log = readFile(videoDir / "client.log");
    // Every saved frame came as h264 and was decoded here.
    int decodedHere = 0;
    // (The first may be the keyframe: "h264, keyframe, decoded by ...".)
    for (auto at = log.find("decoded by h264 (libavcodec)"); at != std::string::npos;
         at = log.find("decoded by h264 (libavcodec)", at + 1))
        ++decodedHere;
    EXPECT_EQ(decodedHere, 4) << log;
    EXPECT_NE(readFile(rawDir / "client.log").find("raw, checksum verified"), std::string::npos);
    EXPECT_NE(log.find("keyframes asked 0"), std::string::npos) << "an intact stream:\n" << log;
    for (int step = 0; step < 4; ++step) {
        const std::string name = "-" + std::to_string(step) + ".png";
        auto decoded = readPng(dir / ("h264" + name));
        auto raw = readPng(dir / ("raw" + name));
        ASSERT_TRUE(decoded.ok() && raw.ok()) << log;
        ASSERT_EQ(decoded->width, SIZE);
        ASSERT_EQ(raw->width, SIZE);
        EXPECT_GT(litPixels(*raw), SIZE * SIZE / 20);
        const Difference d = compareRgb(*decoded, *raw);
        std::printf("step %d: PSNR %.1f dB, mean %.2f, max %d\n", step, d.psnr, d.meanAbs,
                    d.maxChannel);
        EXPECT_GE(d.psnr, 30.0) << "step " << step << " mean " << d.meanAbs;
        EXPECT_LE(d.meanAbs, 3.0) << "step " << step;
    }
    fs::remove_all(dir);
}

// h264 frames of a real server fed to StreamDecoder with their ids changed:
// a hole in the ids before a delta frame (a frame the server dropped) makes
// it skip delta frames and ask for a keyframe once, and the next keyframe
// restores the picture.
TEST_F(NativeClientGLTest, StreamDecoderAsksForAKeyframeAfterAGapAndRecovers) {
    client::Client c;
    ASSERT_TRUE(c.connect("127.0.0.1", server->port(), "/ws").ok());
    p::Hello hello;
    hello.encodings = decodableEncodings();
    ASSERT_TRUE(c.handshake(hello).ok());
    p::SetQuality quality;
    quality.encoding = p::Encoding::H264;
    c.send(p::SetViewport{0, 64, 64});
    c.send(quality);
    c.send(p::OpenDataset{0, DATASET});
    auto opened = c.waitMessage("dataset_opened", 60s);
    ASSERT_TRUE(opened);
    OrbitCamera camera = OrbitCamera::home(std::get<p::DatasetOpened>(*opened).dataset);
    std::vector<client::ReceivedFrame> frames;  // h264 only, in order
    for (int step = 0; step < 12 && frames.size() < 4; ++step) {
        CameraMotion motion;
        motion.azimuthDegrees = 10.0;
        camera.apply(motion);
        const std::uint32_t seq = c.send(camera.toMessage());
        const auto deadline = std::chrono::steady_clock::now() + 30s;
        while (std::chrono::steady_clock::now() < deadline) {
            auto frame = c.waitFrame(30s);
            ASSERT_TRUE(frame);
            c.send(p::FrameAck{0, frame->header.frameId});
            if (frame->header.encoding == p::Encoding::H264) frames.push_back(*frame);
            if (frame->header.inputSeq >= seq) break;
        }
    }
    ASSERT_GE(frames.size(), 4u);
    ASSERT_TRUE(frames[0].header.flags & p::FRAME_KEYFRAME);
    ASSERT_FALSE(frames[1].header.flags & p::FRAME_KEYFRAME);
    ASSERT_FALSE(frames[3].header.flags & p::FRAME_KEYFRAME);
    StreamDecoder decoder;
    std::uint32_t id = 1;
    auto feed = [&](client::ReceivedFrame f, std::uint32_t frameId) {
        f.header.frameId = frameId;
        return decoder.decode(f.header, f.payload);
    };
    auto first = feed(frames[0], id);
    ASSERT_TRUE(first.ok() && first->has_value()) << (first.ok() ? "" : first.error());
    EXPECT_EQ(decoder.lastCodec(), "h264 (libavcodec)");
    auto second = feed(frames[1], ++id);
    ASSERT_TRUE(second.ok() && second->has_value());
    EXPECT_FALSE(decoder.takeKeyframeRequest()) << "an intact stream asks nothing";
    // Frame id + 2: one frame never arrived.
    id += 2;
    auto afterGap = feed(frames[3], id);
    ASSERT_TRUE(afterGap.ok());
    EXPECT_FALSE(afterGap->has_value()) << "a delta frame after a hole is skipped";
    EXPECT_TRUE(decoder.takeKeyframeRequest());
    auto stillWaiting = feed(frames[2], ++id);
    EXPECT_TRUE(stillWaiting.ok() && !stillWaiting->has_value());
    EXPECT_FALSE(decoder.takeKeyframeRequest()) << "asked once per loss";
    auto key = feed(frames[0], ++id);
    ASSERT_TRUE(key.ok() && key->has_value()) << "the keyframe restores the stream";
    EXPECT_EQ(litPixels(**first), litPixels(**key));
    // A keyframe that does not decode: an error, and a new request.
    client::ReceivedFrame broken = frames[0];
    broken.payload.assign(64, 0x55);
    auto bad = feed(broken, ++id);
    EXPECT_FALSE(bad.ok());
    EXPECT_TRUE(decoder.takeKeyframeRequest());
}

TEST_F(NativeClientGLTest, HeadlessScriptRefusesABadScriptBeforeConnecting) {
    const fs::path dir = workDir("headless-bad");
    const int status = runHeadless(dir, "open demo:phantom\nrotate 10\n", server->port());
    EXPECT_EQ(status, 1);
    EXPECT_NE(readFile(dir / "client.log").find("line 2: unknown command 'rotate'"),
              std::string::npos)
        << readFile(dir / "client.log");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace obscura::native
