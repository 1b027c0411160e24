#pragma once
// Shared fixtures for *GLTest: one EGL context for the whole binary, and
// golden-image comparison with stated tolerances (STYLE.md 14).
#include <string>

#include "obscura/render/Renderer.h"
#include "obscura/render/Scene.h"

namespace obscura::test {

// A small scene around a volume: 64x64, orbit camera, deterministic jitter.
Scene makeScene(std::shared_ptr<const Volume> volume, const std::string& preset,
                const std::string& method = "phong", int size = 64);

struct ImageDifference {
    double meanAbs = 0.0;       // mean |a-b| over RGB, in 0..255 units
    double fractionOver = 0.0;  // fraction of pixels with any channel off by > threshold
    int maxAbs = 0;
};
ImageDifference compareFrames(const Frame& a, const Frame& b, int threshold = 8);

// Compares with tests/golden/<name>.png. OBSCURA_UPDATE_GOLDEN=1 rewrites the
// golden instead. On failure writes <name>.actual.png and <name>.diff.png to
// the working directory and returns a message. Tolerance: mean |diff| <= 1.5
// of 255 and at most 1% of pixels off by more than 8 (covers llvmpipe vs
// GPU filtering differences, catches any visible change).
std::string checkGolden(const std::string& name, const Frame& frame);

bool writePng(const std::string& path, const Frame& frame);
// Counts pixels whose RGB differs from the background.
int countForeground(const Frame& frame, glm::vec3 background = glm::vec3(0.0f));

Renderer& sharedRenderer();
// Frees the renderer's GL objects while the context is still current.
void releaseSharedRenderer();

}  // namespace obscura::test
