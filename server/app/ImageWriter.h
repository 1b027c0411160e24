#pragma once
#include <string>

#include "obscura/render/Renderer.h"

namespace obscura {

// Writes an RGBA8 frame with OpenImageIO; the format follows the extension
// (.png, .jpg, .tif, .exr, ...). Alpha is dropped for formats without it.
Status writeFrameImage(const std::string& path, const Frame& frame);

}  // namespace obscura
