#pragma once
// obscura-lhist --gpu-eq2: the local histograms of Eq. 2 (packed) of every
// voxel on the CPU (all threads) and with the compute shader, timed in one
// run, with the largest difference between them
// (docs/methods/lhist-preprocessing.md section 1).
#include <string>

#include "obscura/volume/Volume.h"
#include "render/lhist/LhistPreprocess.h"

namespace obscura {

// Prints the times, their ratio and the largest difference; returns the
// process exit code.
int runLhistEq2Benchmark(const Volume& volume, const LhistParameters& parameters, int threads,
                         const std::string& device);

}  // namespace obscura
