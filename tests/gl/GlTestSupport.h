#pragma once
// Shared fixtures for *GLTest: one EGL context for the whole binary, and
// golden-image comparison with stated tolerances (STYLE.md 14).
#include <functional>
#include <memory>
#include <string>

#include <glm/vec3.hpp>

#include "obscura/render/Renderer.h"
#include "obscura/render/Scene.h"
#include "support/GoldenImage.h"

namespace obscura::test {

// A small scene around a volume: 64x64, orbit camera, deterministic jitter.
Scene makeScene(std::shared_ptr<const Volume> volume, const std::string& preset,
                const std::string& method = "phong", int size = 64);

// makeScene looking down -z, orthographic, one pixel per mm at `size` px
// (a size^3 volume of 1 mm voxels fills the image), black background.
Scene topDownScene(std::shared_ptr<const Volume> volume, const std::string& method,
                   TransferFunction tf, int size = 64);

// Counts pixels whose RGB differs from the background.
int countForeground(const Frame& frame, glm::vec3 background = glm::vec3(0.0f));

// A uint8 volume of `dims` with 1 mm voxels and index axes = world axes,
// valued value(x, y, z); shapeVolume is 255 inside the shape and 0 outside.
std::shared_ptr<const Volume> volumeFrom(glm::ivec3 dims,
                                         const std::function<double(int, int, int)>& value,
                                         const std::string& name = "shape");
std::shared_ptr<const Volume> shapeVolume(glm::ivec3 dims,
                                          const std::function<bool(int, int, int)>& inside,
                                          const std::string& name = "shape");

// The Shepp-Logan phantom of `size`^3 as HU-like int16: 8x its 8-bit
// values less 1000 (negative values, a 16-bit texture).
Volume sheppLoganInt16(int size);

// `colour` with opacity tau per voxel above f = 0.5, transparent below: with
// trilinear filtering between 0 and 255 voxels f = 0.5 falls exactly on the
// voxel faces, so a shape becomes a sharp homogeneous medium.
TransferFunction stepTf(float tau, glm::vec3 colour = glm::vec3(1.0f));

// Sets one "name=value" parameter of the scene's method (fails the test on a
// bad assignment or an unknown method).
void setParameter(Scene& scene, const std::string& assignment);

// Renders with the shared renderer; a failure fails the test and gives an
// empty frame.
Frame renderOk(const Scene& scene);

// A frame stat, or -1 when the frame has none (a missing stat is then an
// assertion's failure, not a crash).
double statOf(const Frame& frame, const std::string& name);

// Mean red (0..255) of the pixels whose centres fall on voxel columns
// [x0, x1] of a view `widthMm` wide, leaving out `marginRows` rows at the
// top and the bottom.
double meanRedOverColumns(const Frame& frame, int x0, int x1, double widthMm, int marginRows);

Renderer& sharedRenderer();
// Frees the renderer's GL objects while the context is still current.
void releaseSharedRenderer();

}  // namespace obscura::test
