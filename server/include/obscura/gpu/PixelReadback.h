#pragma once
// Reads an RGBA8 texture back through a pixel-pack buffer (PBO) and a fence,
// so a caller can overlap the copy with other work on GPU hosts.
#include <cstdint>
#include <vector>

#include "obscura/gpu/GlObjects.h"

namespace obscura {

class PixelReadback {
  public:
    // Starts the copy of an RGBA8 texture's level 0 into the PBO.
    void start(const GlTexture& texture, int width, int height);
    // Waits for the copy and returns tightly packed RGBA8 rows, bottom row first (GL order).
    std::vector<std::uint8_t> finish();

  private:
    GlBuffer mBuffer;
    GlFence mFence;
    std::size_t mCapacity = 0;
    std::size_t mSize = 0;
};

}  // namespace obscura
