#pragma once
// The resolve of a frame drawn with RenderSettings::interleavedJitter.

#include <cstdint>
#include <span>

namespace obscura {

// The ray caster started the four pixels of every 2x2 block a quarter step
// apart (Keller and Heidrich, "Interleaved sampling", EGWR 2001). A 3x3 tent,
// [1 2 1] x [1 2 1] / 16, gives each of the four phases a quarter of every
// pixel's weight, so the resolved pixel is the mean of four strata. At the
// image's edges it mirrors without repeating the edge pixel (x = -1 reads
// x = 1), which keeps the phases balanced there too.
//
// rgba: width x height RGBA8 pixels, every channel filtered in place. About
// 0.5 ms for 1070x859 on one core, vectorised (server/render/Sources.cmake);
// the buffers are the thread's own and reused, so a stream of frames
// allocates nothing.
void resolveInterleavedJitter(std::span<std::uint8_t> rgba, int width, int height);

}  // namespace obscura
