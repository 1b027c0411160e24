#pragma once
// Everything a frame depends on. Renderers read it; sessions own and edit it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/render/Camera.h"
#include "obscura/render/Light.h"
#include "obscura/render/MethodParameters.h"
#include "obscura/render/TransferFunction.h"
#include "obscura/volume/Volume.h"

namespace obscura {

struct RenderSettings {
    float stepVoxels = 0.5f;  // sample spacing in voxels of the smallest spacing
    bool jitter = true;       // per-pixel random ray start (no wood-grain)
    bool emptySpaceSkipping = true;
    bool earlyTermination = true;
    float terminationOpacity = 0.99f;
    glm::vec3 clipMin{0.0f};  // axis-aligned clip box in normalised volume coordinates
    glm::vec3 clipMax{1.0f};
    // Arbitrary clip plane in normalised volume coordinates: points p with
    // dot(xyz, p) + w < 0 are removed. A zero normal disables it.
    glm::vec4 clipPlane{0.0f};
    glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};
    std::uint32_t frameIndex = 0;  // seeds the jitter
    // Tests: count the ray cast's loop iterations into the frame stats
    // rayIterations (all rays) and rayIterationsMax (one ray), with the bound
    // raySampleBound every ray keeps to (costs a readback per frame).
    bool countRaySamples = false;
    // A bricked volume (Scene::bricked) is drawn no finer than this pyramid
    // level (0: as fine as the image can show and the brick pool holds).
    int minBrickLevel = 0;
    // Interactive frames: the ray caster's jitter interleaves four ray starts
    // a quarter step apart over each 2x2 pixel block (Keller and Heidrich,
    // "Interleaved sampling", EGWR 2001) instead of a per-pixel hash. The
    // frame then reports the stat interleavedJitter, and the image is only
    // right once resolveInterleavedJitter() (obscura/render/
    // InterleavedResolve.h) has averaged the four phases.
    bool interleavedJitter = false;
    // A still refined over n frames (docs/methods/baselines.md, "Refined
    // stills"): frame p of n sets p/n, and every jittered pass starts that
    // far into its stratum of the step, so the n frames averaged are the
    // frame of n times the passes. In [0, 1).
    float passOffset = 0.0f;
    // Each of the method's own jittered passes is drawn as this many,
    // stratified alike: a screenshot draws a refined still's passes at
    // once, the frame its refinement reaches (1 to 16).
    int passFactor = 1;
    // GL time a frame may spend building a structure that takes long (a
    // fine light volume), in milliseconds; a build that needs more goes on
    // over the following frames, which draw with a coarse stand-in
    // meanwhile (docs/methods/lightvol.md, "Builds in steps"). 0: every
    // structure is built whole before the frame draws (the harness, the
    // CLI, stills). The render service sets it from its slice budget.
    float structureBudgetMs = 0.0f;

    // Where pass k of the `passes` one frame averages starts, in steps,
    // before the per-pixel jitter is added (uPassOffset).
    float passStart(int k, int passes) const {
        return (static_cast<float>(k) + passOffset) / static_cast<float>(passes);
    }

    Status validate() const;
};

struct TriangleMesh;  // server/render/ao/TriangleMesh.h

// A triangle mesh placed in the scene (docs/meshes.md): drawn and voxelised
// into the occlusion volume by the methods that support meshes (vao, vct).
struct MeshInstance {
    std::string name;
    std::shared_ptr<const TriangleMesh> mesh;  // shared between instances
    std::uint64_t meshId = 0;                  // identifies the triangles for caches
    // Mesh coordinates -> the volume's local frame: mm, index axes, origin
    // at the centre of the volume box (the frame of boxSize()).
    glm::mat4 transform{1.0f};
    glm::vec3 colour{0.85f, 0.85f, 0.8f};
    float opacity = 1.0f;  // scales the surface's alpha and its occlusion
};

// A closed outline drawn over the frame after the method (docs/mpr.md
// section 10): a slice view's plane clipped to the volume box. Vertices in
// the volume's local frame (mm, index axes, origin at the box centre, as
// MeshInstance::transform), in order around the polygon.
struct PlaneOutline {
    std::vector<glm::vec3> polygon;
    glm::vec3 colour{1.0f};
};

// Rows [begin, end) of the viewport, top row 0. A frame can be drawn as a
// sequence of such bands (RenderMethod::supportsTiles), so that no single
// draw holds the GPU for long; an empty band (the default) is the whole
// viewport.
struct RowBand {
    int begin = 0;
    int end = 0;
    bool whole() const { return end <= begin; }
};

// Steps [first, first + count) of a method's sweep (RenderMethod::supportsSweeps):
// dos and mdos composite the frame slice after slice over every pixel, so a
// long frame is drawn as ranges of its slices instead of bands of rows. The
// method keeps the sweep's targets for the requester between ranges; the
// range that ends the sweep reads the image back, the others read nothing.
// An empty range (the default) is the whole sweep. A step is one band of
// rows of one slice, of `bands` equal bands per slice (1..1024, at most the
// viewport's rows; fixed for a sweep): a slice of a huge viewport is longer
// than a turn.
struct SweepRange {
    int first = 0;
    int count = 0;
    int bands = 1;
    bool whole() const { return count <= 0; }
};

class BrickedVolume;  // obscura/render/BrickedVolume.h

struct Scene {
    std::shared_ptr<const Volume> volume;
    // Set for a volume drawn from its brick pyramid (docs/large-volumes.md):
    // emission-absorption and phong sample the pyramid; `volume` is then a
    // proxy, a coarser level in one texture, for every other method.
    std::shared_ptr<BrickedVolume> bricked;
    std::uint64_t volumeId = 0;  // identifies the volume's contents for caches
    TransferFunction transferFunction;
    Camera camera;
    Light light;
    RenderSettings settings;
    std::string method = "phong";
    ParameterValues parameters;  // for `method`; defaults filled in by the renderer
    glm::ivec2 viewport{512, 512};
    RowBand rows;      // the part of the viewport to draw; whole() by default
    SweepRange sweep;  // the part of the sweep to draw; whole() by default
    // Progressive methods that band their batches: a frame whose band does
    // not complete its batch is not shown (the render service keeps such
    // frames back), so it draws the band alone, without the image or its
    // readback (Frame::rgba empty): at 4096² those cost about 100 ms a band.
    bool imageOnBatchEnd = false;
    std::vector<MeshInstance> meshes;
    // Drawn by the renderer after any method, depth-aware against the
    // volume (render/overlay/PlaneOutlinePass.h); empty: nothing drawn.
    std::vector<PlaneOutline> planeOutlines;
    // Structure ids per voxel for vom's structure selection (uint8/uint16,
    // the volume's dims; obscura/volume/LabelVolume.h); null when none.
    std::shared_ptr<const Volume> labels;
    std::uint64_t labelsId = 0;  // identifies the labels' contents for caches

    // Rotation from the volume's local frame (index axes, mm, centred) to
    // world space. Scanned volumes are placed in patient orientation so that
    // superior is world +y and anterior faces the default camera (+z):
    // world = (L, S, -P) of the LPS patient axes. Synthetic volumes keep
    // their index axes.
    glm::mat3 volumeToWorld() const;

    // The unit direction towards the light in the volume's local frame, as
    // the shaders shade with it: the headlight looks along the view, a
    // directional light travels along its direction, and a point light is
    // seen from the camera's target.
    glm::vec3 toLightLocal() const;

    // Local extent of the volume (mm) and its bounding radius.
    glm::vec3 boxSize() const;
    float boundingRadius() const;
};

// Hash of a volume's geometry and voxels, stable across runs (FNV-1a over a
// sample of the bytes plus the sizes; cheap for large volumes).
std::uint64_t volumeFingerprint(const Volume& volume);

}  // namespace obscura
