#pragma once
// Headless OpenGL 4.5 core context through EGL: a hardware device via
// EGL_EXT_platform_device when one exists, else Mesa's surfaceless platform.
#include <string>

#include <EGL/egl.h>

#include "obscura/util/Result.h"

namespace obscura {

struct EglOptions {
    // "" or "auto": first hardware device, else surfaceless.
    // "surfaceless": Mesa surfaceless platform. "N": EGL device number N.
    // Overridden by the environment variable OBSCURA_EGL_DEVICE when set.
    std::string device;
    bool debugContext = false;  // KHR_debug output (also OBSCURA_GL_DEBUG=1)
};

class EglContext {
  public:
    static Result<EglContext> create(const EglOptions& options = {});

    EglContext() = default;
    EglContext(EglContext&& other) noexcept;
    EglContext& operator=(EglContext&& other) noexcept;
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;
    ~EglContext();

    bool valid() const { return mContext != EGL_NO_CONTEXT; }
    // Binds the context to the calling thread (the GL thread).
    Status makeCurrent() const;
    void releaseCurrent() const;

    const std::string& platform() const { return mPlatform; }  // "device N" or "surfaceless"
    const std::string& vendor() const { return mVendor; }
    const std::string& renderer() const { return mRenderer; }
    const std::string& version() const { return mVersion; }
    bool isSoftware() const { return mSoftware; }
    std::string describe() const;

  private:
    void destroy() noexcept;

    EGLDisplay mDisplay = EGL_NO_DISPLAY;
    EGLContext mContext = EGL_NO_CONTEXT;
    std::string mPlatform;
    std::string mVendor;
    std::string mRenderer;
    std::string mVersion;
    bool mSoftware = false;
};

}  // namespace obscura
