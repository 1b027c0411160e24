#pragma once
// The CPU build of DSAT3D's table (DensitySat.h, SatBuildPath::Cpu): for CPU
// rasterisers, where the "GPU" passes run on the same cores but pay for a
// per-lane gather or scatter on every image access.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "render/VolumeTexture.h"

namespace obscura {

// Reads the scalar texture back (its exact texels, R8 or R16), computes the
// table modulo 2^32 on CPU threads and uploads it into the R32UI texture of
// the volume's dims that allocateTable() creates (called on this, the GL,
// thread while the threads scan). valueMap: sums (*valueMap)[q] instead of
// the texel q (one entry per texel value; null: q). stepMs: first readback,
// the pipelined scans (with the readbacks and uploads overlapped), last
// upload, 0.
Status scanDensitySatOnCpu(const VolumeTexture& volume,
                           const std::function<GLuint()>& allocateTable,
                           const std::vector<std::uint32_t>* valueMap,
                           std::array<double, 4>& stepMs);

}  // namespace obscura
