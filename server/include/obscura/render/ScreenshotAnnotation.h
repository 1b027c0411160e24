#pragma once
// Burned-in annotations for screenshots of the 3D view (docs/mpr.md
// section 11): patient-direction labels at the edges, a scale bar for
// orthographic cameras, the method and the transfer-function preset.
// Drawn into a copy: the lossless still whose checksum proves what was
// rendered is never touched. Never patient data: no names, ids, dates or
// dataset names, only what the rendering itself is.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "obscura/render/Scene.h"

namespace obscura {

// Pixels [x0, x1) x [y0, y1), origin at the top-left corner.
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool overlaps(const PixelBox& o) const {
        return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
};

struct ScreenshotAnnotations {
    // Patient directions at the middle of each edge ("" = none).
    std::string left, right, top, bottom;
    std::vector<std::string> lines;  // bottom-left corner, first line on top
    double mmPerPixel = 0.0;         // > 0: a scale bar
};

// What a screenshot of the scene's 3D view says: the patient direction of
// the camera's left, right, up and down axes (from the volume's
// orientation and Scene::volumeToWorld), the scale of an orthographic
// camera (mm per pixel; a perspective image has no one scale), the method
// and the transfer function's preset name ("custom" for any other).
ScreenshotAnnotations annotationsFor(const Scene& scene);

struct AnnotatedImage {
    std::vector<std::uint8_t> rgba;
    std::vector<PixelBox> boxes;  // every pixel that may differ from the input lies in one
};

// A copy of the RGBA8 image (top row first) with the annotations drawn in
// white with a black outline, in the built-in bitmap font scaled by
// max(1, min(width, height) / 256). An item that would overlap another
// or leave the image is left out (labels first, then the scale bar, then
// the lines).
AnnotatedImage drawAnnotations(std::span<const std::uint8_t> rgba, int width, int height,
                               const ScreenshotAnnotations& annotations);

}  // namespace obscura
