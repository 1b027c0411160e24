#include "render/methods/LightVolumeMethod.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "obscura/gpu/SoftwareRasteriser.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "render/CoreStructures.h"
#include "render/RaycastPass.h"
#include "render/GradientSource.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/lighting/IlluminationBuild.h"
#include "render/lighting/IlluminationVolume.h"
#include "render/lighting/LightVolumeLevel.h"

namespace obscura {
namespace {

// FNV-1a over the bytes of the build inputs.
class InputsHash {
  public:
    template <typename T>
    void add(const T& value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (unsigned char b : bytes) mHash = (mHash ^ b) * 1099511628211ull;
    }
    std::uint64_t value() const { return mHash; }

  private:
    std::uint64_t mHash = 1469598103934665603ull;
};

const StructureDeclaration& illuminationDeclaration() {
    static const StructureDeclaration d{
        "illumination volume",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_LIGHT |
            INVALIDATED_BY_PARAMETERS,
        "4 B per illumination voxel (RGBA8; 8 B with compact off or the interpolating lookup; "
        "resolution^3 x volume voxels); "
        "RGBA16F temporaries while building (one per face, plus 1/g_cs^3 of that per face with "
        "chroma subsampling; 8x with supersampled)"};
    return d;
}

const StructureDeclaration& eyeScatteringDeclaration() {
    static const StructureDeclaration d{"eye scattering volume",
                                        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION |
                                            INVALIDATED_BY_LIGHT | INVALIDATED_BY_PARAMETERS |
                                            INVALIDATED_BY_CAMERA,
                                        "eyeScattering only: as the illumination volume"};
    return d;
}

// One entry per volume, replaced when its inputs change (a light sweep does
// not fill the cache with stale volumes): every flag but the volume's is
// rewritten in place, checked against the inputs hash the volume keeps.
constexpr unsigned REWRITTEN_ON_NEW_INPUTS = ~static_cast<unsigned>(INVALIDATED_BY_VOLUME);

// The direction light travels to reach the eye, in the local frame.
glm::vec3 towardsEye(const Scene& scene) {
    return glm::normalize(glm::transpose(scene.volumeToWorld()) * -scene.camera.forward());
}

// lookupFilter's values, in the order of the schema's names.
constexpr double LOOKUP_TRILINEAR = 0.0;
constexpr double LOOKUP_INTERPOLATING = 2.0;
// levelFromImage's values.
constexpr double LEVEL_ON = 1.0;
constexpr double LEVEL_AUTO = 2.0;

bool interpolatingLookup(const ParameterValues& v) {
    return v.number("lookupFilter") == LOOKUP_INTERPOLATING;
}

// levelFromImage on, or auto with a GPU (a CPU rasteriser's finer build
// would hold the shared GL thread for seconds).
bool followsImage(const ParameterValues& v) {
    const double mode = v.number("levelFromImage");
    return mode == LEVEL_ON || (mode == LEVEL_AUTO && !currentContextIsSoftwareRasteriser());
}

// Illumination cells per voxel: `resolution`, or when following the image
// the finest ladder level whose cells are at least a pixel wide in this
// frame (interactive frames at a reduced scale get a coarser level than
// stills) and whose volume fits its share of the GPU budget.
float resolutionOf(const Scene& scene, const ParameterValues& v, std::size_t budgetBytes) {
    if (!followsImage(v)) return static_cast<float>(v.number("resolution"));
    const bool wide = !v.flag("compact") || interpolatingLookup(v);  // RGBA16F
    return imageLevelResolution(scene.volume->dims, scene.boxSize(), scene.volume->spacing,
                                v.flag("isotropicCells"),
                                pixelFootprintMm(scene.camera, scene.viewport),
                                imageLevelCellCap(budgetBytes, wide ? 8.0 : 4.0));
}

LightVolumeInputs inputsFor(const Scene& scene, const ParameterValues& v, std::size_t budgetBytes) {
    const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
    LightVolumeInputs in;
    in.pointLight = scene.light.type == LightType::Point;
    // Headlight: from the camera along the view direction, as RaycastPass.
    glm::vec3 travel = scene.camera.forward();
    if (scene.light.type == LightType::Directional) travel = glm::normalize(scene.light.direction);
    in.travel = glm::normalize(toLocal * travel);
    in.position = toLocal * scene.light.position;
    in.resolution = resolutionOf(scene, v, budgetBytes);
    in.isotropicCells = v.flag("isotropicCells");
    in.blendFaces = v.flag("blendFaces");
    in.coneAngle = static_cast<float>(v.number("coneAngle"));
    in.coneExponent = static_cast<float>(v.number("coneExponent"));
    in.scattering = v.flag("scattering");
    in.chromaSubsampling = static_cast<int>(v.number("chromaSubsampling"));
    in.compact = v.flag("compact");
    in.supersampled = v.flag("supersampled");
    // With the eye pass, the incoming light stays samples (the eye pass reads
    // them) and the eye volume gets the coefficients.
    in.interpolatingCoefficients = interpolatingLookup(v) && !v.flag("eyeScattering");
    in.clipMin = scene.settings.clipMin;
    in.clipMax = scene.settings.clipMax;
    in.clipPlane = scene.settings.clipPlane;
    return in;
}

std::uint64_t inputsKey(const Scene& scene, const LightVolumeInputs& in) {
    InputsHash h;
    h.add(scene.volumeId);
    h.add(scene.transferFunction.hash());
    h.add(in.pointLight);
    h.add(in.travel);
    h.add(in.position);
    h.add(in.resolution);
    h.add(in.isotropicCells);
    h.add(in.blendFaces);
    h.add(in.coneAngle);
    h.add(in.coneExponent);
    h.add(in.scattering);
    h.add(in.chromaSubsampling);
    h.add(in.compact);
    h.add(in.interpolatingCoefficients);
    h.add(in.supersampled);
    h.add(in.clipMin);
    h.add(in.clipMax);
    h.add(in.clipPlane);
    return h.value();
}

// The illumination lookup's range per axis in texture space, [lo, hi]: the
// whole box on the faces the light enters through (the white border: nothing
// outside absorbs), the last cell centre on the others (the light there has
// crossed the volume).
std::pair<glm::vec3, glm::vec3> lookupRange(const LightVolumeInputs& in, glm::vec3 box,
                                            glm::ivec3 cells) {
    const EntryFaces entry = lightEntryFaces(in, box);
    glm::vec3 lo(0.0f);
    glm::vec3 hi(1.0f);
    for (int k = 0; k < 3; ++k) {
        const float halfCell = 0.5f / static_cast<float>(std::max(cells[k], 1));
        if (!entry.low[k]) lo[k] = halfCell;
        if (!entry.high[k]) hi[k] = 1.0f - halfCell;
    }
    return {lo, hi};
}

// A build whose temporaries are at most this (2^16 cells, two faces of
// RGBA16F) is built whole even under a structure budget: on llvmpipe that
// is a few tens of milliseconds. Previews are planned to stay within it.
constexpr std::size_t PREVIEW_BYTES = std::size_t{65536} * 16;
// The builds in steps of all requesters together hold at most this in
// temporaries; one that would pass it is built whole.
constexpr std::size_t MAX_PENDING_BYTES = std::size_t{2} << 30;
constexpr std::size_t MAX_LEVELS_PER_SESSION = 2;

// The preview's inputs: `inputs` at the finest halving of its resolution
// whose build stays within PREVIEW_BYTES (its hash marks it a preview).
LightVolumeInputs previewInputs(const Scene& scene, const LightVolumeInputs& inputs,
                                float referenceStepMm) {
    LightVolumeInputs coarse = inputs;
    coarse.supersampled = false;
    for (int halvings = 0; halvings < 8; ++halvings) {
        coarse.resolution *= 0.5f;
        auto plan = IlluminationBuild::plan(scene.volume->dims, scene.boxSize(), referenceStepMm,
                                            coarse, 0);
        if (plan && (*plan)->temporaryBytes() <= PREVIEW_BYTES) break;
    }
    return coarse;
}

float minSpacingOf(const Scene& scene) {
    const glm::dvec3 spacing = scene.volume->spacing;
    return static_cast<float>(std::min({spacing.x, spacing.y, spacing.z}));
}

void logStepsOf(const IlluminationBuild& build, const IlluminationVolume& built) {
    const glm::ivec3 d = build.dims();
    const double wallMs = std::chrono::duration<double, std::milli>(
                              IlluminationBuild::Clock::now() - build.plannedAt())
                              .count();
    spdlog::debug("lightvol: {}x{}x{} cells built in {} steps, {:.0f} ms of GL work in {:.0f} ms",
                  d.x, d.y, d.z, build.calls(), built.buildMs(), wallMs);
}

}  // namespace

struct LightVolumeMethod::Pending {
    std::unique_ptr<IlluminationBuild> build;  // the level's build in steps
    std::shared_ptr<IlluminationVolume> preview;
    // The frame in progress, fixed by its first band: what it shades with,
    // for which inputs, and whether it draws at all (a pass that would
    // repeat the preview's picture only advances the build).
    std::shared_ptr<IlluminationVolume> frameVolume;
    std::uint64_t frameKey = 0;
    bool framePreview = false;
    bool frameSkipped = false;
    std::uint64_t lastUse = 0;  // LightVolumeMethod::mUses when last asked for
};

struct LightVolumeMethod::Illumination {
    std::shared_ptr<IlluminationVolume> volume;
    bool preview = false;
    double progress = 1.0;  // of the level's build
    double stepMs = 0.0;    // GL time this call spent on builds
    Pending* pending = nullptr;
};

LightVolumeMethod::LightVolumeMethod() = default;
LightVolumeMethod::~LightVolumeMethod() = default;

void LightVolumeMethod::forget(std::uint64_t requester) {
    for (auto& [key, pending] : mPending)
        if (key.first == requester) pending->frameVolume.reset();
}

void LightVolumeMethod::depart(std::uint64_t requester) {
    std::erase_if(mPending, [&](const auto& entry) { return entry.first.first == requester; });
}

LightVolumeMethod::Pending& LightVolumeMethod::pendingFor(std::uint64_t requester,
                                                          const std::string& cacheKey) {
    auto& slot = mPending[{requester, cacheKey}];
    if (!slot) slot = std::make_unique<Pending>();
    slot->lastUse = ++mUses;
    // A session keeps the builds of its two latest levels (interactive and
    // still): those of a volume or level it left go, with what they pin.
    std::vector<std::uint64_t> uses;
    for (const auto& [key, pending] : mPending)
        if (key.first == requester) uses.push_back(pending->lastUse);
    if (uses.size() > MAX_LEVELS_PER_SESSION) {
        std::sort(uses.begin(), uses.end(), std::greater<>());
        const std::uint64_t oldestKept = uses[MAX_LEVELS_PER_SESSION - 1];
        std::erase_if(mPending, [&](const auto& entry) {
            return entry.first.first == requester && entry.second->lastUse < oldestKept;
        });
    }
    return *slot;
}

std::size_t LightVolumeMethod::pendingBytes() const {
    std::size_t bytes = 0;
    for (const auto& [key, pending] : mPending)
        if (pending->build && pending->build->begun()) bytes += pending->build->temporaryBytes();
    return bytes;
}

Result<std::shared_ptr<IlluminationVolume>> LightVolumeMethod::previewFor(
    RenderContext& context, const VolumeTexture& scalar, const TransferFunctionTexture& tf,
    const LightVolumeInputs& inputs, std::uint64_t key, Pending& pending) {
    InputsHash h;
    h.add(key);
    h.add(std::uint64_t{0x70726576696577});  // "preview"
    if (pending.preview && pending.preview->inputsKey() == h.value()) return pending.preview;
    const Scene& scene = context.scene();
    const LightVolumeInputs coarse = previewInputs(scene, inputs, minSpacingOf(scene));
    auto built = IlluminationVolume::build(context.programs(), scalar, tf, scene.boxSize(),
                                           minSpacingOf(scene), coarse, h.value());
    if (!built) return built.error();
    pending.preview = *built;
    return pending.preview;
}

Result<LightVolumeMethod::Illumination> LightVolumeMethod::illuminationFor(
    RenderContext& context, const VolumeTexture& scalar, const TransferFunctionTexture& tf,
    const LightVolumeInputs& inputs, std::uint64_t key, const std::string& cacheKey) {
    using Clock = IlluminationBuild::Clock;
    const auto start = Clock::now();
    const Scene& scene = context.scene();
    Illumination lit;
    const float budgetMs = scene.settings.structureBudgetMs;
    if (budgetMs > 0.0f) lit.pending = &pendingFor(context.requester(), cacheKey);
    auto current = std::dynamic_pointer_cast<IlluminationVolume>(context.cache().lookup(cacheKey));
    if (current && current->inputsKey() == key) {
        lit.volume = current;
        if (lit.pending) lit.pending->build.reset();  // its temporaries go
        return lit;
    }
    // A build begins in steps on the second frame that asks for its inputs:
    // a light or headlight dragged gets a new preview each frame, and no
    // fine build is started and dropped on every one.
    Pending* pending = lit.pending;
    const bool fresh = pending && (!pending->build || pending->build->inputsKey() != key);
    std::unique_ptr<IlluminationBuild> whole;
    if (!pending || fresh) {
        auto plan = IlluminationBuild::plan(scalar.dims(), scene.boxSize(), minSpacingOf(scene),
                                            inputs, key);
        if (!plan) return plan.error();
        whole = std::move(*plan);
    }
    if (fresh) pending->build = std::move(whole);
    // Built whole without a budget, when as small as a preview, or with no
    // room left to keep it between frames.
    if (pending && (pending->build->temporaryBytes() <= PREVIEW_BYTES ||
                    (!pending->build->begun() &&
                     pendingBytes() + pending->build->temporaryBytes() > MAX_PENDING_BYTES)))
        whole = std::move(pending->build);
    IlluminationBuild& build = whole ? *whole : *pending->build;
    if (whole || !fresh) {
        std::optional<Clock::time_point> deadline;
        if (!whole)
            deadline = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double, std::milli>(budgetMs));
        if (Status st = build.advance(context.programs(), scalar, tf, deadline); !st)
            return st.error();
    }
    lit.progress = build.progress();
    if (build.done()) {
        auto finished = build.finish(context.programs());
        if (!finished) return finished.error();
        if (!whole) logStepsOf(build, **finished);
        if (pending) pending->build.reset();
        lit.volume = *finished;
        context.cache().insert(cacheKey, lit.volume);
    } else {
        auto preview = previewFor(context, scalar, tf, inputs, key, *pending);
        if (!preview) return preview.error();
        lit.volume = *preview;
        lit.preview = true;
    }
    lit.stepMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return lit;
}

const std::vector<ParameterSpec>& LightVolumeMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"resolution",
         ParameterType::Float,
         0.125,
         1.0,
         {0.5},
         {},
         "Illumination voxels per volume voxel along each axis (memory and build time scale "
         "with its cube)"},
        {"levelFromImage",
         ParameterType::Enum,
         0.0,
         0.0,
         {1.0},
         {"off", "on", "auto"},
         "Illumination cells about a pixel wide instead of `resolution`: the finest of 1, 1/2, "
         "1/4, 1/8 cells per voxel whose cells are at least a pixel wide at the volume's "
         "centre (at most 2^24 cells); each level is cached, so interactive frames at a "
         "reduced scale and stills keep theirs. Under a structure budget (the render "
         "service) a fine level is built over several frames, a coarse preview shading "
         "meanwhile. auto: on with a GPU, off on a CPU rasteriser (llvmpipe)"},
        {"isotropicCells",
         ParameterType::Bool,
         0.0,
         1.0,
         {1.0},
         {},
         "Cells of one size in mm on every axis (smallest voxel spacing / resolution); off: "
         "resolution x the voxels per axis, long cells along thick slices"},
        {"lookupJitter",
         ParameterType::Float,
         0.0,
         2.0,
         {0.0},
         {},
         "Per-pixel random shift of the illumination lookup along the light, in cells, centred "
         "on shadowBias: turns the cell lattice's terraces into noise the passes average"},
        {"lookupFilter",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"trilinear", "cubic", "interpolating"},
         "Reconstruction of the illumination at a sample: trilinear (1 fetch; kinks at the "
         "cell faces show as the cell lattice), cubic B-spline (8 fetches; no kinks, shadows "
         "smoothed by about a cell) or interpolating cubic B-spline (8 fetches of prefiltered "
         "coefficients: no kinks, no smoothing; RGBA16F, 8 B per cell)"},
        {"supersampled",
         ParameterType::Bool,
         0.0,
         1.0,
         {0.0},
         {},
         "Propagate the light on a grid twice as fine per axis and store each cell's mean: "
         "cell averages instead of point samples of the light (against the lattice of "
         "surfaces sampled by coarse cells; the build's time and temporaries as at twice "
         "the resolution, the structure as at this one)"},
        {"passes",
         ParameterType::Int,
         1.0,
         16.0,
         {1.0},
         {},
         "Jittered passes averaged per frame (ray start and lookup jitter stratified)"},
        {"blendFaces",
         ParameterType::Bool,
         0.0,
         1.0,
         {1.0},
         {},
         "Also propagate from the second largest face and blend (no popping when the "
         "principal axis flips; up to twice the build time)"},
        {"scattering",
         ParameterType::Bool,
         0.0,
         1.0,
         {1.0},
         {},
         "Propagate chromaticity (colour bleeding through tinted media); off: shadows only"},
        {"chromaSubsampling",
         ParameterType::Int,
         1.0,
         4.0,
         {1.0},
         {},
         "Chroma subsampling factor g_cs: chromaticity propagated at resolution / g_cs with "
         "g_cs times longer steps (opacity corrected), transmittance at full resolution"},
        {"eyeScattering",
         ParameterType::Bool,
         0.0,
         1.0,
         {0.0},
         {},
         "Second pass: outgoing light blurred back to front towards the camera and combined "
         "(chroma averaged, larger transmittance); redone on every camera move"},
        {"compact",
         ParameterType::Bool,
         0.0,
         1.0,
         {1.0},
         {},
         "Store the illumination the ray caster reads as RGBA8 (4 B per cell) instead of "
         "RGBA16F; propagation runs in RGBA16F either way"},
        {"coneAngle",
         ParameterType::Float,
         0.0,
         std::numbers::pi / 4.0,
         {0.4},
         {},
         "Largest half-angle (radians, <= pi/4) of the cone the chromaticity is blurred in; "
         "scaled by 1 - opacity per voxel"},
        {"coneExponent",
         ParameterType::Float,
         0.0,
         64.0,
         {8.0},
         {},
         "Phong-lobe exponent beta weighting the cone's neighbours by cos^beta"},
        {"shadowBias",
         ParameterType::Float,
         0.0,
         2.0,
         {0.25},
         {},
         "Illumination lookups move this many illumination cells towards the light (against "
         "self-shadowing of surfaces by coarse cells; shifts shadows by as much)"},
        {"ambient",
         ParameterType::Float,
         0.0,
         1.0,
         {0.0},
         {},
         "Unshadowed ambient term, ambient * TF colour (reference-light's ambient)"},
        {"specular",
         ParameterType::Float,
         0.0,
         2.0,
         {0.25},
         {},
         "Blinn-Phong specular, times the transmittance and the gradient-magnitude fade"},
        {"shininess", ParameterType::Float, 1.0, 256.0, {32.0}, {}, "Blinn-Phong exponent"},
        {"fadeLow",
         ParameterType::Float,
         0.0,
         0.5,
         {0.004},
         {},
         "Gradient magnitude (per voxel, f in [0,1]) below which the specular term is off"},
        {"fadeHigh",
         ParameterType::Float,
         0.0,
         0.5,
         {0.04},
         {},
         "Gradient magnitude above which the specular term is fully on"},
        reconstructionParameter(),
        gradientsParameter(),
    };
    return schema;
}

std::vector<StructureDeclaration> LightVolumeMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(illuminationDeclaration());
    list.push_back(eyeScatteringDeclaration());
    list.push_back(core_structures::referenceStepTransferFunctionTable());
    return list;
}

std::string LightVolumeMethod::illuminationKey(const Scene& scene, std::size_t budgetBytes) {
    StructureKey key(scene, "lightvol", illuminationDeclaration(), REWRITTEN_ON_NEW_INPUTS);
    // One entry per level of the ladder (at most four), each rewritten in
    // place on new inputs: switching between interactive and still frames
    // does not rebuild. The parameters as the renderer resolves them: a
    // caller's scene may set only some (tests look structures up with theirs).
    const std::vector<ParameterSpec>& schema = LightVolumeMethod().parameters();
    ParameterValues v = ParameterValues::defaults(schema);
    for (const auto& [name, value] : scene.parameters.all())
        if (!v.set(schema, name, value)) return key.str();
    if (followsImage(v)) key.with("level", resolutionOf(scene, v, budgetBytes));
    return key.str();
}

std::string LightVolumeMethod::eyeScatteringKey(const Scene& scene) {
    return StructureKey(scene, "lightvol-eye", eyeScatteringDeclaration(), REWRITTEN_ON_NEW_INPUTS)
        .str();
}

Status LightVolumeMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;

    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    // The propagation corrects opacity to each segment's length from the
    // TF's reference step (1 voxel), whatever the ray step.
    const auto tfReference = context.voxelStepTransferFunctionTexture();

    const LightVolumeInputs inputs = inputsFor(scene, v, context.cache().budgetBytes());
    const std::uint64_t key = inputsKey(scene, inputs);
    const float minSpacing = minSpacingOf(scene);
    const std::string cacheKey = illuminationKey(scene, context.cache().budgetBytes());
    auto lit = illuminationFor(context, **scalar, *tfReference, inputs, key, cacheKey);
    if (!lit) return lit.error();
    // The bands of one frame shade alike: the first fixes the volume, even
    // if the build ends (or another session's frame installs it) midway.
    const bool firstBand = scene.rows.whole() || scene.rows.begin == 0;
    bool skipped = false;
    if (Pending* pending = lit->pending) {
        if (firstBand || !pending->frameVolume || pending->frameKey != key) {
            pending->frameVolume = lit->volume;
            pending->frameKey = key;
            pending->framePreview = lit->preview;
            // A later pass of a final frame (imageOnBatchEnd) would send the
            // preview's picture again: it only advances the build.
            pending->frameSkipped = lit->preview && scene.imageOnBatchEnd;
        }
        lit->volume = pending->frameVolume;
        lit->preview = pending->framePreview;
        skipped = pending->frameSkipped;
    }
    std::shared_ptr<IlluminationVolume> illumination = lit->volume;
    context.noteUse(cacheKey, illumination->memoryBytes());
    context.setStat("lightvolRebuilt", lit->stepMs > 0.0 ? 1.0 : 0.0);
    context.setStat("lightvolResolution", inputs.resolution);
    context.setStat("lightvolPreview", lit->preview ? 1.0 : 0.0);
    context.setStat("lightvolBuildProgress", lit->progress);
    context.setStat("buildStepMs", lit->stepMs);
    context.setStat("lightvolBuildMs", illumination->buildMs());
    context.setStat("lightvolBuildBytes", static_cast<double>(illumination->buildBytes()));
    context.setStat("lightvolPropagations",
                    static_cast<double>(illumination->propagations().size()));
    context.setStat("lightvolPrincipalAxis", illumination->propagations()[0].axis);
    context.setStat("lightvolPrincipalWeight", illumination->propagations()[0].weight);
    if (lit->preview) {
        // Refined like a progressive frame until the level's volume is in
        // (RenderService::progressiveProgress).
        context.setStat("samples", 1.0);
        context.setStat("converged", 0.0);
        context.setStat("buildProgress", lit->progress);
    }
    if (skipped) {
        context.setStat("batchComplete", 0.0);
        context.setStat("structureOnly", 1.0);  // no rows drawn: not the rows' cost
        context.skipImage();
        return {};
    }

    // The eye pass: redone when the camera direction or the illumination
    // changes, never otherwise.
    std::shared_ptr<IlluminationVolume> shadingVolume = illumination;
    if (v.flag("eyeScattering")) {
        const glm::vec3 eyeTravel = towardsEye(scene);
        LightVolumeInputs eyeInputs = inputs;
        eyeInputs.interpolatingCoefficients = interpolatingLookup(v);
        InputsHash h;
        h.add(illumination->inputsKey());
        h.add(eyeTravel);
        h.add(eyeInputs.interpolatingCoefficients);
        const std::string eyeKey = eyeScatteringKey(scene);
        auto eye = std::dynamic_pointer_cast<IlluminationVolume>(context.cache().lookup(eyeKey));
        const bool eyeRebuild = !eye || eye->inputsKey() != h.value();
        if (eyeRebuild) {
            auto built = IlluminationVolume::buildEyeScattering(
                context.programs(), **scalar, *tfReference, scene.boxSize(), minSpacing,
                *illumination, eyeInputs, eyeTravel, h.value());
            if (!built) return built.error();
            eye = *built;
            context.cache().insert(eyeKey, eye);
        }
        context.noteUse(eyeKey, eye->memoryBytes());
        context.setStat("lightvolEyeRebuilt", eyeRebuild ? 1.0 : 0.0);
        context.setStat("lightvolEyeBuildMs", eye->buildMs());
        shadingVolume = eye;
    }

    PhongParameters shading;
    shading.ambient = static_cast<float>(v.number("ambient"));
    shading.specular = static_cast<float>(v.number("specular"));
    shading.shininess = static_cast<float>(v.number("shininess"));
    shading.fadeLow = static_cast<float>(v.number("fadeLow"));
    shading.fadeHigh = static_cast<float>(v.number("fadeHigh"));
    shading.passes = static_cast<int>(v.number("passes"));
    // Towards the light from the volume centre (local frame).
    glm::vec3 toLight = -inputs.travel;
    if (inputs.pointLight && glm::dot(inputs.position, inputs.position) > 1e-12f)
        toLight = glm::normalize(inputs.position);
    const glm::vec3 box = scene.boxSize();
    const glm::vec3 cellMm = box / glm::vec3(shadingVolume->dims());
    const float biasMm =
        static_cast<float>(v.number("shadowBias")) * std::max({cellMm.x, cellMm.y, cellMm.z});
    const glm::vec3 offset = toLight * biasMm / box;
    const float jitterMm =
        static_cast<float>(v.number("lookupJitter")) * std::max({cellMm.x, cellMm.y, cellMm.z});
    const glm::vec3 jitterSpan = toLight * jitterMm / box;
    // Without the specular term no normal is needed: the ray caster reads the
    // scalar volume instead of the gradient volume (fewer bytes per fetch).
    const bool diffuseOnly = shading.specular <= 0.0f;
    RaycastExtension extension;
    extension.defines = {{"SHADING_LIGHTVOL", "1"}};
    extension.bind = [&](const GlProgram& p) {
        glBindTextureUnit(BINDING_LIGHTVOL, shadingVolume->texture().id());
        p.set("uLightvolOffset", offset);
        p.set("uLightvolJitter", jitterSpan);
        const auto [clampLo, clampHi] = lookupRange(inputs, box, shadingVolume->dims());
        p.set("uLightvolClampLo", clampLo);
        p.set("uLightvolClampHi", clampHi);
        // The preview's cells are several millimetres: looked up trilinearly
        // they draw their lattice as bands over every surface, so it is
        // looked up through the cubic B-spline (soft shadows for a moment).
        p.set("uLightvolCubic",
              v.number("lookupFilter") != LOOKUP_TRILINEAR || lit->preview ? 1 : 0);
        const glm::vec3 grid(shadingVolume->dims());
        const glm::vec3 texels(shadingVolume->textureDims());
        p.set("uLightvolTexScale", grid / texels);
        p.set("uLightvolTexOffset", glm::vec3(static_cast<float>(shadingVolume->apron())) / texels);
        if (diffuseOnly) {
            p.set("uLightColor", scene.light.color * scene.light.intensity);
            p.set("uAmbient", shading.ambient);
        }
    };
    context.setStat("lightvolGradientFetch", diffuseOnly ? 0.0 : 1.0);
    return drawRaycast(context, target, diffuseOnly ? RaycastShading::None : RaycastShading::Phong,
                       shading, &extension);
}

}  // namespace obscura
