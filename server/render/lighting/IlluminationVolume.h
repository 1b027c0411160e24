#pragma once
// lightvol's structure: the RGBA illumination volume of ropinski2010 (rgb the
// propagated chromaticity, a the transmittance to the light), built on the
// GPU by slice-by-slice propagation along the principal axis away from the
// light (shaders/lightvol_propagate.comp), optionally along the second
// largest face too, with chroma optionally at a coarser resolution, merged
// into one RGBA8 (or RGBA16F) texture (lightvol_blend.comp). The optional
// eye pass derives a second volume from it per camera direction.
// docs/methods/lightvol.md.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"

namespace obscura {

class ProgramCache;

// Everything the illumination depends on besides the volume and the TF, in
// the volume's local frame (index axes, mm, centred on the box).
struct LightVolumeInputs {
    bool pointLight = false;
    glm::vec3 travel{0.0f, 0.0f, -1.0f};  // directional: unit direction the light travels
    glm::vec3 position{0.0f};             // point light
    float resolution = 0.5f;              // illumination voxels per volume voxel, per axis
    // Cells of equal size in mm on every axis (the smallest spacing over
    // `resolution`) instead of `resolution` x the voxels per axis: on thick
    // slices the per-voxel rule makes cells several times longer along the
    // slice axis, whose trilinear lookups then terrace the shadows.
    bool isotropicCells = true;
    bool blendFaces = true;
    float coneAngle = 0.5f;  // radians, at most pi/4
    float coneExponent = 8.0f;
    bool scattering = true;
    int chromaSubsampling = 1;  // g_cs: chroma at resolution / g_cs (1: off)
    bool compact = true;        // RGBA8 result (else RGBA16F); propagation is RGBA16F always
    // The result holds the coefficients of the illumination's interpolating
    // cubic B-spline (shaders/bspline_prefilter.comp), RGBA16F whatever
    // `compact`: a B-spline lookup of them passes through the cells' values.
    bool interpolatingCoefficients = false;
    // Propagate on a grid twice as fine per axis and keep each cell's mean of
    // its 2^3 fine cells (8x the build's temporaries and about its time).
    bool supersampled = false;
    glm::vec3 clipMin{0.0f};
    glm::vec3 clipMax{1.0f};
    glm::vec4 clipPlane{0.0f};
};

// One propagation: along `axis`, slices in the order of `sign` (+1: index
// increasing), from a light at `lightPosition` (point lights, projected onto
// the entry face F0) and weighted by `weight` in the blend.
struct PropagationAxis {
    int axis = 2;
    int sign = -1;
    float weight = 1.0f;
    glm::vec3 lightPosition{0.0f};
};

// The faces of the volume's box the light enters through, per axis: the low
// (index 0) and the high face. A directional light enters through the faces
// its travel direction points into (none parallel to it), a point light
// through the faces it lies beyond. Beyond those faces the light is white
// and unattenuated; beyond the others it has crossed the volume. Pure CPU.
struct EntryFaces {
    glm::bvec3 low{false};
    glm::bvec3 high{false};
};
EntryFaces lightEntryFaces(const LightVolumeInputs& inputs, glm::vec3 boxSize);

// The principal axis (largest face seen from the light) and, when blending
// and the light is off the face centre, the second one, with the weights
// a_k = 1 - 2 acos(|cos angle(light, axis k)|) / pi normalised to sum 1.
// Pure CPU, unit-tested.
std::vector<PropagationAxis> choosePropagationAxes(const LightVolumeInputs& inputs,
                                                   glm::vec3 boxSize);

class IlluminationVolume : public GpuStructure {
  public:
    // Most cells a propagation grid may have (1 GiB per RGBA16F temporary):
    // a build asking for more (a large volume at a fine resolution, times 8
    // when supersampled) fails before it allocates.
    static constexpr double MAX_PROPAGATION_CELLS = 134217728.0;  // 2^27, 512^3

    // tfReference: the TF table at the reference step (1 voxel), whose
    // opacities the propagation corrects to each segment's length.
    static Result<std::shared_ptr<IlluminationVolume>> build(
        ProgramCache& programs, const VolumeTexture& volume,
        const TransferFunctionTexture& tfReference, glm::vec3 boxSize, float referenceStepMm,
        const LightVolumeInputs& inputs, std::uint64_t inputsKey);

    // The eye pass over `incoming` (paper 4.1, last paragraphs): outgoing
    // light propagated back to front towards the camera (`towardsEye`: unit,
    // local frame, the direction light travels to reach the eye), blurred
    // in a cone, combined with `incoming` (chroma averaged, the larger
    // transmittance). Same size and format as `incoming`.
    static Result<std::shared_ptr<IlluminationVolume>> buildEyeScattering(
        ProgramCache& programs, const VolumeTexture& volume,
        const TransferFunctionTexture& tfReference, glm::vec3 boxSize, float referenceStepMm,
        const IlluminationVolume& incoming, const LightVolumeInputs& inputs, glm::vec3 towardsEye,
        std::uint64_t inputsKey);

    // RGBA8/16F, linear, white border; B-spline coefficients when the inputs ask.
    const GlTexture& texture() const { return mTexture; }
    glm::ivec3 dims() const { return mDims; }  // the grid of cells
    // Cells of apron around the grid in the texture: 1 for coefficients
    // (those just outside the grid), else 0.
    int apron() const { return mApron; }
    glm::ivec3 textureDims() const { return mDims + 2 * mApron; }
    std::uint64_t inputsKey() const { return mInputsKey; }
    const std::vector<PropagationAxis>& propagations() const { return mPropagations; }
    double buildMs() const { return mBuildMs; }  // glFinish to glFinish
    std::size_t memoryBytes() const override { return mBytes; }
    // Largest GPU memory of the build's temporaries (RGBA16F propagations).
    std::size_t buildBytes() const { return mBuildBytes; }

    // The texture's texels (textureDims()) as RGBA floats, x fastest (tests).
    std::vector<glm::vec4> readBack() const;

  private:
    friend class IlluminationBuild;  // assembles the volume it built

    GlTexture mTexture;
    glm::ivec3 mDims{0};
    int mApron = 0;
    std::uint64_t mInputsKey = 0;
    std::vector<PropagationAxis> mPropagations;
    double mBuildMs = 0.0;
    std::size_t mBytes = 0;
    std::size_t mBuildBytes = 0;
};

// Illumination-volume size for a volume of `volumeDims` voxels spanning
// `boxSize` mm and a resolution factor: `resolution` x the voxels per axis,
// or with `isotropic` cells of (smallest voxel spacing / resolution) mm on
// every axis. At least 2 cells per axis.
glm::ivec3 illuminationDims(glm::ivec3 volumeDims, glm::vec3 boxSize, float resolution,
                            bool isotropic);

}  // namespace obscura
