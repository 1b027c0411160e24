#include "obscura/render/ScreenshotAnnotation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "obscura/render/OrientationLabels.h"
#include "render/annotate/BitmapFont.h"

namespace obscura {

namespace {

std::string upper(std::string text) {
    for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return text;
}

// The largest 1, 2 or 5 x 10^k mm whose bar is at most a quarter of the
// width; 0 when even the smallest would be under 8 pixels.
double scaleBarMm(double mmPerPixel, int width) {
    const double most = 0.25 * width * mmPerPixel;
    if (!(most > 0.0) || !std::isfinite(most)) return 0.0;
    const double decade = std::pow(10.0, std::floor(std::log10(most)));
    for (double step : {5.0, 2.0, 1.0})
        if (step * decade <= most) return step * decade / mmPerPixel >= 8.0 ? step * decade : 0.0;
    return 0.0;
}

std::string mmText(double mm) {
    char text[32];
    std::snprintf(text, sizeof text, mm >= 1.0 ? "%.0f mm" : "%.2g mm", mm);
    return text;
}

class Canvas {
  public:
    Canvas(std::vector<std::uint8_t>& rgba, int width, int height, int scale)
        : mRgba(rgba), mWidth(width), mHeight(height), mScale(scale) {}

    int scale() const { return mScale; }
    int textWidth(const std::string& text) const {
        return text.empty()
                   ? 0
                   : static_cast<int>(text.size()) * bitmap_font::ADVANCE * mScale - mScale;
    }
    int textHeight() const { return bitmap_font::GLYPH_HEIGHT * mScale; }
    // The box text at (x, y) paints, outline included.
    PixelBox textBox(int x, int y, const std::string& text) const {
        return {x - mScale, y - mScale, x + textWidth(text) + mScale, y + textHeight() + mScale};
    }
    bool inside(const PixelBox& b) const {
        return b.x0 >= 0 && b.y0 >= 0 && b.x1 <= mWidth && b.y1 <= mHeight;
    }

    // Outline first (every lit block grown by one block, black), then the
    // glyphs in white, so the text reads on any background.
    void text(int x, int y, const std::string& s) {
        for (int pass = 0; pass < 2; ++pass)
            for (std::size_t i = 0; i < s.size(); ++i) {
                const auto& g = bitmap_font::glyph(s[i]);
                const int gx = x + static_cast<int>(i) * bitmap_font::ADVANCE * mScale;
                for (int row = 0; row < bitmap_font::GLYPH_HEIGHT; ++row)
                    for (int col = 0; col < bitmap_font::GLYPH_WIDTH; ++col) {
                        if (!(g[row] & (0x10 >> col))) continue;
                        const PixelBox block{gx + col * mScale, y + row * mScale,
                                             gx + (col + 1) * mScale, y + (row + 1) * mScale};
                        if (pass == 0)
                            fill({block.x0 - mScale, block.y0 - mScale, block.x1 + mScale,
                                  block.y1 + mScale},
                                 0);
                        else
                            fill(block, 255);
                    }
            }
    }
    void bar(const PixelBox& b) {
        fill({b.x0 - mScale, b.y0 - mScale, b.x1 + mScale, b.y1 + mScale}, 0);
        fill(b, 255);
    }

  private:
    void fill(const PixelBox& b, std::uint8_t grey) {
        for (int y = std::max(0, b.y0); y < std::min(mHeight, b.y1); ++y)
            for (int x = std::max(0, b.x0); x < std::min(mWidth, b.x1); ++x) {
                std::uint8_t* p = &mRgba[(static_cast<std::size_t>(y) * mWidth + x) * 4];
                p[0] = p[1] = p[2] = grey;
                p[3] = 255;
            }
    }

    std::vector<std::uint8_t>& mRgba;
    int mWidth, mHeight, mScale;
};

// Places items that fit and overlap nothing placed before.
class Layout {
  public:
    explicit Layout(const Canvas& canvas) : mCanvas(canvas) {}
    bool place(const PixelBox& box) {
        if (!mCanvas.inside(box)) return false;
        for (const PixelBox& b : mBoxes)
            if (b.overlaps(box)) return false;
        mBoxes.push_back(box);
        return true;
    }
    const std::vector<PixelBox>& boxes() const { return mBoxes; }

  private:
    const Canvas& mCanvas;
    std::vector<PixelBox> mBoxes;
};

}  // namespace

ScreenshotAnnotations annotationsFor(const Scene& scene) {
    ScreenshotAnnotations a;
    if (scene.volume) {
        // World -> local (volumeToWorld is a rotation) -> patient (the
        // index axes' directions; the local frame has the index axes).
        const glm::dmat3 toLocal = glm::transpose(glm::dmat3(scene.volumeToWorld()));
        glm::dmat3 direction = scene.volume->direction;
        for (int i = 0; i < 3; ++i)
            if (glm::length(direction[i]) > 0.0) direction[i] = glm::normalize(direction[i]);
        auto label = [&](glm::vec3 world) {
            return patientDirectionLabel(direction * (toLocal * glm::dvec3(world)));
        };
        const glm::vec3 right = scene.camera.right(), up = scene.camera.trueUp();
        a.left = label(-right);
        a.right = label(right);
        a.top = label(up);
        a.bottom = label(-up);
    }
    if (scene.camera.projection == Projection::Orthographic && scene.viewport.y > 0)
        a.mmPerPixel = static_cast<double>(scene.camera.orthoHeight) / scene.viewport.y;
    a.lines.push_back(upper(scene.method));
    const auto presets = TransferFunction::presetNames();
    const std::string& tf = scene.transferFunction.name();
    const bool preset = std::find(presets.begin(), presets.end(), tf) != presets.end();
    a.lines.push_back("TF " + (preset ? upper(tf) : std::string("CUSTOM")));
    return a;
}

AnnotatedImage drawAnnotations(std::span<const std::uint8_t> rgba, int width, int height,
                               const ScreenshotAnnotations& a) {
    AnnotatedImage out;
    out.rgba.assign(rgba.begin(), rgba.end());
    if (width <= 0 || height <= 0 ||
        out.rgba.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4)
        return out;
    Canvas canvas(out.rgba, width, height, std::max(1, std::min(width, height) / 256));
    Layout layout(canvas);
    const int s = canvas.scale();
    const int margin = 3 * s;
    const int th = canvas.textHeight();
    auto text = [&](int x, int y, const std::string& t) {
        if (!t.empty() && layout.place(canvas.textBox(x, y, t))) canvas.text(x, y, t);
    };
    text((width - canvas.textWidth(a.top)) / 2, margin, a.top);
    text((width - canvas.textWidth(a.bottom)) / 2, height - margin - th, a.bottom);
    text(margin, (height - th) / 2, a.left);
    text(width - margin - canvas.textWidth(a.right), (height - th) / 2, a.right);

    if (const double mm = scaleBarMm(a.mmPerPixel, width); mm > 0.0) {
        const int length = static_cast<int>(std::lround(mm / a.mmPerPixel));
        const PixelBox bar{width - margin - length, height - margin - 2 * s, width - margin,
                           height - margin};
        const std::string label = mmText(mm);
        const int lx = width - margin - canvas.textWidth(label);
        const int ly = bar.y0 - 3 * s - th;
        const PixelBox grown{bar.x0 - s, bar.y0 - s, bar.x1 + s, bar.y1 + s};
        const PixelBox labelBox = canvas.textBox(lx, ly, label);
        if (canvas.inside(labelBox) && layout.place(grown)) {
            canvas.bar(bar);
            text(lx, ly, label);
        }
    }
    int y = height - margin - th;
    for (auto it = a.lines.rbegin(); it != a.lines.rend(); ++it, y -= th + 3 * s)
        text(margin, y, *it);
    out.boxes = layout.boxes();
    return out;
}

}  // namespace obscura
