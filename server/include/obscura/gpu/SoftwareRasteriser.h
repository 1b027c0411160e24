#pragma once
// Whether OpenGL runs on a CPU rasteriser (Mesa's llvmpipe or softpipe, or
// SwiftShader) rather than a GPU: the choices that depend on it (SAT build
// path and scan schedule, GPU timing, lightvol's level from the image, the
// slice budget) ask here, from the GL_RENDERER string.
#include <string>
#include <string_view>

#include "obscura/gpu/GlObjects.h"

namespace obscura {

inline bool isSoftwareRasteriser(std::string_view glRenderer) {
    return glRenderer.find("llvmpipe") != std::string_view::npos ||
           glRenderer.find("softpipe") != std::string_view::npos ||
           glRenderer.find("SwiftShader") != std::string_view::npos;
}

// The current context's renderer (false without a current context).
inline bool currentContextIsSoftwareRasteriser() {
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return name != nullptr && isSoftwareRasteriser(name);
}

}  // namespace obscura
