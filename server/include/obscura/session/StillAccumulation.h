#pragma once
// The idle still refined over several frames (docs/methods/baselines.md,
// "Refined stills"; PROTOCOL.md "Progressive frames"): frame p of n is drawn
// with its jittered ray starts p/n of a stratum later
// (RenderSettings::passOffset), and each frame sent is the mean of the
// passes drawn so far. After n frames the still is the frame of n
// stratified passes, which a single frame of a CPU rasteriser cannot afford.
// The sums are 16-bit per channel (n <= 256 keeps them exact) and held only
// while a still is refined. Render thread only.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace obscura {

class StillAccumulation {
  public:
    // Most passes a refinement may sum: 256 x 255 still fits 16 bits.
    static constexpr int MAX_PASSES = 256;

    // Adds a frame of `width` x `height` RGBA8 pixels as pass `pass` and
    // replaces `rgba` with the mean of the passes so far. Pass 0, a frame of
    // another size, or a pass out of order starts over with this frame
    // alone. Returns the number of passes in the mean.
    int add(std::vector<std::uint8_t>& rgba, int width, int height, int pass);

    // Frees the sums (the refinement ended, or a new still begins elsewhere).
    void release();

    int passes() const { return mPasses; }
    std::size_t memoryBytes() const { return mSum.capacity() * sizeof(std::uint16_t); }

  private:
    void restart(std::span<const std::uint8_t> rgba, int width, int height);

    std::vector<std::uint16_t> mSum;
    int mWidth = 0;
    int mHeight = 0;
    int mPasses = 0;
};

}  // namespace obscura
