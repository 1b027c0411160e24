#include "obscura/gpu/EglContext.h"

#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include <EGL/eglext.h>
#include <GL/gl.h>
#include <spdlog/spdlog.h>

#include "obscura/gpu/GlDebug.h"
#include "obscura/gpu/SoftwareRasteriser.h"

namespace obscura {
namespace {

bool hasExtension(const char* list, std::string_view name) {
    if (list == nullptr) return false;
    std::string_view all(list);
    std::size_t pos = 0;
    while ((pos = all.find(name, pos)) != std::string_view::npos) {
        const std::size_t end = pos + name.size();
        const bool startOk = pos == 0 || all[pos - 1] == ' ';
        const bool endOk = end == all.size() || all[end] == ' ';
        if (startOk && endOk) return true;
        pos = end;
    }
    return false;
}

template <typename Fn>
Fn eglProc(const char* name) {
    return reinterpret_cast<Fn>(eglGetProcAddress(name));
}

struct DisplayChoice {
    EGLDisplay display = EGL_NO_DISPLAY;
    std::string platform;
    bool software = false;
};

// Lists EGL devices; empty if the client lacks EGL_EXT_device_enumeration.
std::vector<EGLDeviceEXT> queryDevices() {
    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(clientExtensions, "EGL_EXT_device_enumeration")) return {};
    auto queryDevicesExt = eglProc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    if (queryDevicesExt == nullptr) return {};
    EGLint count = 0;
    if (!queryDevicesExt(0, nullptr, &count) || count <= 0) return {};
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    queryDevicesExt(count, devices.data(), &count);
    devices.resize(static_cast<std::size_t>(count));
    return devices;
}

bool isSoftwareDevice(EGLDeviceEXT device) {
    auto queryDeviceString = eglProc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    if (queryDeviceString == nullptr) return false;
    return hasExtension(queryDeviceString(device, EGL_EXTENSIONS), "EGL_MESA_device_software");
}

Result<DisplayChoice> deviceDisplay(EGLDeviceEXT device, int index, bool software) {
    auto getPlatformDisplay = eglProc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (getPlatformDisplay == nullptr)
        return makeError("EglContext::create(): eglGetPlatformDisplayEXT is missing");
    EGLDisplay display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
    if (display == EGL_NO_DISPLAY)
        return makeError("EglContext::create(): no display for EGL device " +
                         std::to_string(index));
    return DisplayChoice{display, "device " + std::to_string(index), software};
}

Result<DisplayChoice> surfacelessDisplay() {
    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless"))
        return makeError(
            "EglContext::create(): no hardware EGL device and no "
            "EGL_MESA_platform_surfaceless (install libegl-mesa0 and libgl1-mesa-dri)");
    auto getPlatformDisplay = eglProc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    EGLDisplay display =
        getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY)
        return makeError("EglContext::create(): the surfaceless platform gave no display");
    return DisplayChoice{display, "surfaceless", true};
}

Result<DisplayChoice> chooseDisplay(const std::string& request) {
    if (request == "surfaceless") return surfacelessDisplay();
    const std::vector<EGLDeviceEXT> devices = queryDevices();
    if (!request.empty() && request != "auto") {
        char* end = nullptr;
        const long index = std::strtol(request.c_str(), &end, 10);
        if (end == request.c_str() || *end != '\0' || index < 0)
            return makeError("EglContext::create(): device '" + request +
                             "' is neither 'auto', 'surfaceless' nor a device number");
        if (static_cast<std::size_t>(index) >= devices.size())
            return makeError("EglContext::create(): EGL device " + request +
                             " requested but only " + std::to_string(devices.size()) + " found");
        const auto device = devices[static_cast<std::size_t>(index)];
        return deviceDisplay(device, static_cast<int>(index), isSoftwareDevice(device));
    }
    // Prefer hardware: the first device that is not Mesa's software rasteriser.
    for (std::size_t i = 0; i < devices.size(); ++i) {
        if (isSoftwareDevice(devices[i])) continue;
        auto choice = deviceDisplay(devices[i], static_cast<int>(i), false);
        if (!choice) continue;
        EGLint major = 0, minor = 0;
        if (eglInitialize(choice->display, &major, &minor)) return choice;
        spdlog::warn("EGL device {} failed to initialise, trying the next", i);
    }
    return surfacelessDisplay();
}

const char* glString(GLenum name) {
    const auto* s = glGetString(name);
    return s != nullptr ? reinterpret_cast<const char*>(s) : "?";
}

}  // namespace

Result<EglContext> EglContext::create(const EglOptions& options) {
    std::string request = options.device;
    if (const char* env = std::getenv("OBSCURA_EGL_DEVICE"); env != nullptr && *env != '\0')
        request = env;
    bool debug = options.debugContext;
#ifndef NDEBUG
    debug = true;  // debug builds always report GL errors through KHR_debug
#endif
    if (const char* env = std::getenv("OBSCURA_GL_DEBUG"); env != nullptr && *env == '1')
        debug = true;

    auto choice = chooseDisplay(request);
    if (!choice) return choice.error();

    EglContext context;
    context.mDisplay = choice->display;
    context.mPlatform = choice->platform;
    context.mSoftware = choice->software;

    EGLint major = 0, minor = 0;
    if (!eglInitialize(context.mDisplay, &major, &minor))
        return makeError("EglContext::create(): eglInitialize failed on " + context.mPlatform +
                         " (EGL error 0x" + std::to_string(eglGetError()) + ")");
    const char* displayExtensions = eglQueryString(context.mDisplay, EGL_EXTENSIONS);
    if (!hasExtension(displayExtensions, "EGL_KHR_no_config_context") ||
        !hasExtension(displayExtensions, "EGL_KHR_surfaceless_context"))
        return makeError("EglContext::create(): " + context.mPlatform +
                         " lacks EGL_KHR_no_config_context or EGL_KHR_surfaceless_context");
    if (!eglBindAPI(EGL_OPENGL_API))
        return makeError("EglContext::create(): eglBindAPI(EGL_OPENGL_API) failed");

    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 4,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 5,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_CONTEXT_OPENGL_DEBUG,
                                 debug ? EGL_TRUE : EGL_FALSE,
                                 EGL_NONE};
    context.mContext =
        eglCreateContext(context.mDisplay, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
    if (context.mContext == EGL_NO_CONTEXT)
        return makeError("EglContext::create(): no OpenGL 4.5 core context on " +
                         context.mPlatform);
    if (Status status = context.makeCurrent(); !status) return status.error();

    context.mVendor = glString(GL_VENDOR);
    context.mRenderer = glString(GL_RENDERER);
    context.mVersion = glString(GL_VERSION);
    if (isSoftwareRasteriser(context.mRenderer)) context.mSoftware = true;
    if (debug) installGlDebugCallback();
    return context;
}

EglContext::EglContext(EglContext&& other) noexcept {
    *this = std::move(other);
}

EglContext& EglContext::operator=(EglContext&& other) noexcept {
    if (this != &other) {
        destroy();
        mDisplay = std::exchange(other.mDisplay, EGL_NO_DISPLAY);
        mContext = std::exchange(other.mContext, EGL_NO_CONTEXT);
        mPlatform = std::move(other.mPlatform);
        mVendor = std::move(other.mVendor);
        mRenderer = std::move(other.mRenderer);
        mVersion = std::move(other.mVersion);
        mSoftware = other.mSoftware;
    }
    return *this;
}

EglContext::~EglContext() {
    destroy();
}

void EglContext::destroy() noexcept {
    if (mContext != EGL_NO_CONTEXT) {
        eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(mDisplay, mContext);
        mContext = EGL_NO_CONTEXT;
    }
    // The display is not terminated: EGL displays are shared per process and
    // terminating one would pull it from under another context.
    mDisplay = EGL_NO_DISPLAY;
}

Status EglContext::makeCurrent() const {
    if (!eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, mContext))
        return makeError("EglContext::makeCurrent(): eglMakeCurrent failed (EGL error " +
                         std::to_string(eglGetError()) + ")");
    return {};
}

void EglContext::releaseCurrent() const {
    eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

std::string EglContext::describe() const {
    return mRenderer + " (" + mVendor + ", OpenGL " + mVersion + ", EGL " + mPlatform + ")";
}

}  // namespace obscura
