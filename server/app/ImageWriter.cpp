#include "ImageWriter.h"

#include <OpenImageIO/imageio.h>

namespace obscura {

Status writeFrameImage(const std::string& path, const Frame& frame) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out)
        return makeError("writeFrameImage(): no image format for '" + path +
                         "': " + OIIO::geterror());
    // Frames are composited over an opaque background: store RGB.
    OIIO::ImageSpec spec(frame.width, frame.height, 3, OIIO::TypeDesc::UINT8);
    if (!out->open(path, spec)) return makeError("writeFrameImage(): " + out->geterror());
    const OIIO::stride_t pixelStride = 4;
    if (!out->write_image(OIIO::TypeDesc::UINT8, frame.rgba.data(), pixelStride))
        return makeError("writeFrameImage(): " + out->geterror());
    if (!out->close()) return makeError("writeFrameImage(): " + out->geterror());
    return {};
}

}  // namespace obscura
