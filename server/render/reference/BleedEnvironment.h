#pragma once
// Ground truth for lhist's environment terms (ropinski2008 section 4.1,
// docs/methods/reference-bleed.md): per voxel and hemisphere the
// environment colour E_env and occlusion O_env, gathered directly instead
// of from clustered histograms. reference-bleed shades with them through
// lhist's own shading code, so that lhist against it measures the
// histogram/cluster approximation and not the shading model.
//
// Hemispheres as in LocalHistograms.h: split by the plane through the voxel
// normal to the gradient of f there (flat: the z axis), forward = the side
// the gradient points into; what lies on the plane counts half in each.
//
// Weightings:
// - Transmittance (the physical reference): D directions of a spherical
//   Fibonacci set from the voxel centre x, each composited front to back
//   through the TF-applied volume out to r (in d_min), the volume seen as
//   the histograms see it: every voxel a cube of its own value f (the
//   one-voxel-step TF of it, linear in the table), outside the volume
//   empty, and x's own cube left out (with it, the open side of a surface
//   voxel would start inside its own matter and read O = 1):
//       O = sum_i T_i a_i = 1 - T(r),   E = sum_i T_i a_i c_i,
//   a_i = 1 - (1 - tau_a(f_i))^(h / d_min), T_i the transmittance before
//   step i, then averaged over the hemisphere's directions. O is
//   reference-ao's obscurance 1 - V with R = r; E the light of single-bounce
//   ambient transport from the neighbourhood with every voxel emitting its
//   TF colour, what is seen first counting most.
// - Histogram: lhist's own sum with every voxel its own cluster,
//       sum_y w(y) (tau_a tau_rgb, tau_a)(bin of f(y)) / (N_h M(r)),
//   w = 1 / (|x - y| / d_min)^2, the TF averaged per bin as LhistTable
//   does (computeEnvironmentTable itself is used). This is lhist in the
//   limit nc -> infinity: lhist against it measures the clustering alone.
//
// How they relate: a voxel at distance d fills the solid angle 1 / d^2, so
// the 1/d^2 weight turns the voxel sum into the direction average of
// (1/r) integral_0^r tau_a(s) ds, the mean one-voxel opacity along each
// ray, with nothing hiding what lies behind it. Both are 1 inside an opaque
// block and 0 in empty space; in a uniform medium of one-voxel opacity
// alpha the histogram gives alpha, the transmittance 1 - (1 - alpha)^r; an
// opaque wall at distance d along a ray counts (r - d) / r in the histogram
// and 1 with transmittance.
//
// Flat faces: the open hemisphere of a voxel in the face layer of an opaque
// object runs along that layer, whose voxels stop every ray leaving the
// centre cube through a side face: O_open ~ 0.6 (histogram: the plane's
// half weights, 0.21 at r = 6). Physically the face is unoccluded; the
// voxel-centre placement both share puts it there. openOffset = 1 starts
// the open side's rays one voxel out, as lhist's isosurface offset does,
// and then gives a flat face O = 0 (a visible-surface reference; lhist's
// DVR mode has no such offset, so its error then includes the placement).
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/volume/Volume.h"

namespace obscura {

enum class BleedWeighting { Transmittance = 0, Histogram = 1 };

struct BleedEnvironmentParameters {
    BleedWeighting weighting = BleedWeighting::Transmittance;
    int radius = 4;           // r in d_min, as lhist's
    int directions = 256;     // transmittance: rays over the whole sphere
    float stepVoxels = 0.5f;  // transmittance: quadrature step in d_min
    // transmittance: voxels along the outward normal (minus the gradient of
    // f) the open (backward) hemisphere's rays start from, faded in from 0
    // at |grad f| = fadeLow to 1 at fadeHigh (per d_min); 0: at the centre,
    // lhist's placement. See the note below on flat faces.
    float openOffset = 0.0f;
    float fadeLow = 0.004f;
    float fadeHigh = 0.04f;
    int bins = 256;   // histogram: lhist's bins (LhistParameters::bins)
    int threads = 0;  // 0: one per hardware thread
};

struct BleedEnvironment {
    glm::ivec3 dims{0};
    // (E_env.rgb, O_env) per voxel, x fastest.
    std::vector<glm::vec4> forward;
    std::vector<glm::vec4> backward;
};

// `count` unit vectors of the spherical Fibonacci lattice: z = 1 - (2k + 1)
// / count, azimuth stepping by the golden angle; equal solid angle each.
std::vector<glm::vec3> fibonacciSphere(int count);

// Both hemispheres' (E_env.rgb, O_env) of one voxel.
struct BleedEntries {
    glm::vec4 forward{0.0f};
    glm::vec4 backward{0.0f};
};

// The gathering, set up once for a volume, TF and parameters (binned
// values, the step-corrected TF per voxel, directions or sphere offsets),
// then asked voxel by voxel; entries() is safe to call from several threads.
class BleedGatherer {
  public:
    static Result<std::unique_ptr<BleedGatherer>> create(
        const Volume& volume, std::span<const glm::vec4> voxelStepTf,
        const BleedEnvironmentParameters& parameters);
    ~BleedGatherer();
    BleedEntries entries(int x, int y, int z) const;

  private:
    BleedGatherer() = default;
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

// Volume lookups computeBleedEnvironment would make (voxels x directions x
// steps, or voxels x sphere offsets), and the most it agrees to: it runs on
// the render thread, and 2e10 is ~3 minutes at the ~1e8 lookups/s of this
// 2-core machine; beyond that it fails with a message instead.
inline constexpr double MAX_BLEED_GATHER_WORK = 2e10;
double bleedGatherWork(const Volume& volume, const BleedEnvironmentParameters& parameters);

// Every voxel's entries, on parameters.threads workers.
// `voxelStepTf`: the TF table at the one-voxel step (entry i at f = i /
// (size - 1), straight colour and opacity), as
// RenderContext::voxelStepTransferFunctionTexture() holds it.
Result<BleedEnvironment> computeBleedEnvironment(const Volume& volume,
                                                 std::span<const glm::vec4> voxelStepTf,
                                                 const BleedEnvironmentParameters& parameters);

// Both hemispheres as RGBA32F 3D textures, read with texelFetch per voxel
// as lhist reads its table entries.
class BleedEnvironmentTexture : public GpuStructure {
  public:
    static std::shared_ptr<BleedEnvironmentTexture> build(const BleedEnvironment& environment,
                                                          double computeMs);
    const GlTexture& forward() const { return mForward; }
    const GlTexture& backward() const { return mBackward; }
    glm::ivec3 dims() const { return mDims; }
    double computeMs() const { return mComputeMs; }
    std::size_t memoryBytes() const override {
        return static_cast<std::size_t>(mDims.x) * mDims.y * mDims.z * 2 * sizeof(glm::vec4);
    }

  private:
    GlTexture mForward;
    GlTexture mBackward;
    glm::ivec3 mDims{0};
    double mComputeMs = 0.0;
};

}  // namespace obscura
