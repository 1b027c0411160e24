#pragma once
// Reads an RGBA8 texture back through a pixel-pack buffer (PBO) and a fence,
// so a caller can overlap the copy with other work on GPU hosts.
#include <chrono>
#include <cstdint>
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"

namespace obscura {

class PixelReadback {
  public:
    // Starts the copy of rows [firstRow, firstRow + rows) (GL order: row 0
    // at the bottom) of an RGBA8 texture's level 0, `width` texels wide,
    // into the PBO; an error when the PBO cannot be allocated.
    Status start(const GlTexture& texture, int width, int rows, int firstRow = 0);
    // Waits for the copy, at most `timeout`, and returns tightly packed RGBA8
    // rows, bottom row first (GL order); an error when the wait timed out.
    Result<std::vector<std::uint8_t>> finish(std::chrono::nanoseconds timeout);

  private:
    GlBuffer mBuffer;
    GlFence mFence;
    std::size_t mCapacity = 0;
    std::size_t mSize = 0;
};

}  // namespace obscura
