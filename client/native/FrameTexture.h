#pragma once
// The one module of the native client that makes GL calls of its own (ImGui's
// backend makes the rest): a move-only texture holding the latest frame, drawn
// into the window with a framebuffer blit (no shaders needed), and the window
// readback used for screenshots of what is actually on screen.
#include <cstdint>

#include "FrameImage.h"

namespace obscura::native {

// A rectangle of the window in framebuffer pixels, origin top-left.
struct PixelRect {
    int x = 0;
    int y = 0;
    int width = 0;
    int height = 0;
};

class FrameTexture {
  public:
    FrameTexture();
    ~FrameTexture();
    FrameTexture(FrameTexture&& other) noexcept;
    FrameTexture& operator=(FrameTexture&& other) noexcept;
    FrameTexture(const FrameTexture&) = delete;
    FrameTexture& operator=(const FrameTexture&) = delete;

    void upload(const RgbaImage& image);
    bool empty() const { return mWidth == 0; }
    // Scales the frame to fill `target` (nearest at 1:1, linear otherwise:
    // interactive frames arrive at a fraction of the viewport).
    void draw(const PixelRect& target, int framebufferHeight) const;

  private:
    void release();
    std::uint32_t mTexture = 0;
    std::uint32_t mFramebuffer = 0;
    int mWidth = 0;
    int mHeight = 0;
};

void clearWindow(int framebufferWidth, int framebufferHeight);

// Reads a rectangle of the back buffer (what the next swap shows) as RGBA8,
// top row first.
RgbaImage readWindowPixels(const PixelRect& rect, int framebufferHeight);

}  // namespace obscura::native
