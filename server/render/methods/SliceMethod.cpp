#include "render/methods/SliceMethod.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "obscura/gpu/GlAllocation.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/SampleCount.h"
#include "render/BandScissor.h"
#include "render/CoreStructures.h"
#include "render/PassAccumulation.h"
#include "render/RaycastPass.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"

namespace obscura {
namespace {

constexpr int MAX_KERNEL_TAPS = 81;  // slice_step.frag
constexpr int MAX_SLICES = 8192;
// The targets of sweeps kept between ranges, all requesters together: one
// 4096^2 sweep (52 B/pixel with its pass accumulation) and a few smaller.
// A sweep that would pass it is drawn whole at once.
constexpr std::size_t MAX_KEPT_SWEEP_BYTES = std::size_t{2} << 30;

const StructureDeclaration& sliceBuffersDeclaration() {
    static const StructureDeclaration d{"slice buffers", INVALIDATED_BY_VIEWPORT,
                                        "36 B/pixel (2 x RGBA32F colour + 2 x R16F occlusion)"};
    return d;
}

// Ping-pong colour (RGBA32F) and occlusion (R16F) targets at the viewport size.
class SliceBuffers : public GpuStructure {
  public:
    // Checked allocations (GlAllocation.h): a kept sweep's targets come from
    // a client's viewport.
    static Result<std::shared_ptr<SliceBuffers>> create(int width, int height) {
        auto b = std::make_shared<SliceBuffers>();
        for (int i = 0; i < 2; ++i) {
            auto color = allocateTexture2D(GL_RGBA32F, width, height, "SliceBuffers::create()");
            if (!color) return color.error();
            auto occlusion = allocateTexture2D(GL_R16F, width, height, "SliceBuffers::create()");
            if (!occlusion) return occlusion.error();
            b->color[i] = std::move(*color);
            b->occlusion[i] = std::move(*occlusion);
            for (GLuint id : {b->color[i].id(), b->occlusion[i].id()}) {
                glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
                glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
                glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
                glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            }
            b->framebuffer[i] = createFramebuffer();
            const GLuint fb = b->framebuffer[i].id();
            glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, b->color[i].id(), 0);
            glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT1, b->occlusion[i].id(), 0);
            const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
            glNamedFramebufferDrawBuffers(fb, 2, buffers);
        }
        b->bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 2 * 18;
        return b;
    }
    std::size_t memoryBytes() const override { return bytes; }

    GlTexture color[2];
    GlTexture occlusion[2];
    GlFramebuffer framebuffer[2];
    std::size_t bytes = 0;
};

const std::vector<ParameterSpec>& occlusionSchema() {
    static const std::vector<ParameterSpec> schema = {
        {"aperture",
         ParameterType::Float,
         1.0,
         80.0,
         {5.0},
         {},
         "Cone aperture theta in degrees: the half-angle of the light cone blurred into the "
         "occlusion buffer per slice (larger: softer, wider shadows); the tilt is limited to "
         "90 - theta - 1 degrees"},
        {"falloff",
         ParameterType::Enum,
         0.0,
         0.0,
         {1.0},
         {"linear", "gaussian"},
         "Kernel weight over the cone section: W = 1 - k (Eq. 10), or smoothed with a Gaussian "
         "exp(-k^2 / 0.32)"},
        {"kernelTaps",
         ParameterType::Int,
         1.0,
         9.0,
         {3.0},
         {},
         "Kernel samples per axis over the ellipse's bounding box (taps^2 occlusion-buffer "
         "fetches per pixel and slice)"},
        {"ambient",
         ParameterType::Float,
         0.0,
         1.0,
         {0.0},
         {},
         "Unoccluded ambient term, ambient * TF colour (reference-light's ambient)"},
        {"occlusionModel",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"over", "paper"},
         "Light from the occlusion buffer: over (l = 1 - occ, O composited with the over "
         "operator, O <= 1) or the paper's Eqs. 13-14 (l = 1 / (1 + occ), O = occ + a)"},
        {"sliceJitter",
         ParameterType::Bool,
         0.0,
         1.0,
         {1.0},
         {},
         "Shift each pixel's samples by a random fraction of the slice distance (against the "
         "rings of planes at one depth)"},
        {"passes",
         ParameterType::Int,
         1.0,
         16.0,
         {2.0},
         {},
         "Slice stacks per frame with stratified shifts, averaged"},
        {"tapSpacing",
         ParameterType::Float,
         0.0,
         4.0,
         {1.0},
         {},
         "Largest tap spacing in pixels: where the kernel spans fewer pixels than kernelTaps "
         "times this along an axis, neighbouring taps are merged (weighted centre, summed "
         "weight) to one per spacing, down to one fetch (0: always every tap)"},
        reconstructionParameter(),
    };
    return schema;
}

}  // namespace

std::string_view SliceMethod::name() const {
    switch (mShading) {
        case SliceShading::Plain:
            return "slices";
        case SliceShading::HeadlightOcclusion:
            return "dos";
        case SliceShading::DirectionalOcclusion:
            return "mdos";
    }
    return "slices";
}

std::string_view SliceMethod::description() const {
    switch (mShading) {
        case SliceShading::Plain:
            return "View-aligned slices composited front to back, unshaded (the slice renderer of "
                   "dos/mdos without occlusion).";
        case SliceShading::HeadlightOcclusion:
            return "Directional occlusion shading (Schott 2009): view-aligned slices with an "
                   "occlusion buffer blurred per slice by a circular kernel; light from the "
                   "viewer.";
        case SliceShading::DirectionalOcclusion:
            return "Multidirectional occlusion shading (solteszova2010): the occlusion buffer is "
                   "blurred per slice by an elliptical cone-section kernel tilted towards the "
                   "light, anywhere in the view hemisphere; no precomputation. A light beyond "
                   "90 - aperture - 1 degrees from the view (or behind the viewer) is clamped to "
                   "that tilt, reported by the stats mdosTiltClamped and mdosRequestedTiltDegrees.";
    }
    return "";
}

const std::vector<ParameterSpec>& SliceMethod::parameters() const {
    static const std::vector<ParameterSpec> none;
    return mShading == SliceShading::Plain ? none : occlusionSchema();
}

std::vector<StructureDeclaration> SliceMethod::structures() const {
    return {
        core_structures::scalarVolume(),
        core_structures::transferFunctionTable(),
        sliceBuffersDeclaration(),
        core_structures::passAccumulation(),
    };
}

// A sweep's targets: the ping-pong slice buffers, the pass accumulation
// (more than one pass) and how far the sweep got.
struct SliceMethod::Sweep {
    std::shared_ptr<SliceBuffers> buffers;
    std::shared_ptr<PassAccumulation> accumulation;  // null for one pass
    int width = 0;
    int height = 0;
    int steps = 0;
    int next = 0;         // the first step not drawn
    int current = 0;      // the slice buffer holding the pass's composite so far
    double tapSum = 0.0;  // occlusion fetches so far (stat mdosMeanTaps)
    std::size_t bytes() const {
        return buffers->memoryBytes() + (accumulation ? accumulation->memoryBytes() : 0);
    }
};

SliceMethod::SliceMethod(SliceShading shading) : mShading(shading) {}
SliceMethod::~SliceMethod() = default;

void SliceMethod::forget(std::uint64_t requester) {
    mSweeps.erase(requester);
}

Result<SliceMethod::Sweep*> SliceMethod::sweepFor(RenderContext& context, Sweep& whole, int passes,
                                                  int steps, int first, int& end) {
    const glm::ivec2 size = context.scene().viewport;
    const std::uint64_t requester = context.requester();
    if (first > 0) {  // goes on: only with the targets it began with
        const auto it = mSweeps.find(requester);
        const Sweep* kept = it == mSweeps.end() ? nullptr : it->second.get();
        if (kept == nullptr || kept->next != first || kept->steps != steps ||
            kept->width != size.x || kept->height != size.y)
            return makeError(
                "SliceMethod::render(): no sweep of this frame kept to go on from "
                "step " +
                std::to_string(first));
        return it->second.get();
    }
    mSweeps.erase(requester);  // a sweep begins: one per requester
    if (end < steps) {
        if (auto kept = keepSweep(size, passes, steps)) {
            context.setStat("sweepKeptBytes", static_cast<double>((*kept)->bytes()));
            return mSweeps.insert_or_assign(requester, std::move(*kept)).first->second.get();
        }
        end = steps;  // no room to keep one: drawn whole now
    }
    // Drawn whole: the viewport's shared scratch.
    auto buffers = context.viewportScratch<SliceBuffers>("slice-buffers", sliceBuffersDeclaration(),
                                                         size.x, size.y);
    if (!buffers) return buffers.error();
    whole.buffers = *buffers;
    if (passes > 1) {
        auto accumulation = context.viewportScratch<PassAccumulation>(
            "pass-accumulation", core_structures::passAccumulation(), size.x, size.y);
        if (!accumulation) return accumulation.error();
        whole.accumulation = *accumulation;
    }
    whole.steps = steps;
    return &whole;
}

Result<std::unique_ptr<SliceMethod::Sweep>> SliceMethod::keepSweep(glm::ivec2 size, int passes,
                                                                   int steps) const {
    // Sizes checked before anything is allocated: the kept total stays bounded.
    const std::size_t pixels = static_cast<std::size_t>(size.x) * static_cast<std::size_t>(size.y);
    std::size_t bytes = pixels * (36 + (passes > 1 ? 16 : 0));
    for (const auto& [id, sweep] : mSweeps) bytes += sweep->bytes();
    if (bytes > MAX_KEPT_SWEEP_BYTES)
        return makeError("SliceMethod: kept sweeps would exceed their budget");
    auto sweep = std::make_unique<Sweep>();
    auto buffers = SliceBuffers::create(size.x, size.y);
    if (!buffers) return buffers.error();
    sweep->buffers = std::move(*buffers);
    if (passes > 1) {
        auto accumulation = PassAccumulation::create(size.x, size.y);
        if (!accumulation) return accumulation.error();
        sweep->accumulation = std::move(*accumulation);
    }
    sweep->width = size.x;
    sweep->height = size.y;
    sweep->steps = steps;
    return sweep;
}

Status SliceMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;
    const std::vector<ShaderDefine> defines =
        reconstructionDefines(reconstructionOf(v), *scene.volume);
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "slice_step.frag"}}, defines);
    if (!program) return program.error();
    auto finalProgram = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "slice_final.frag"}});
    if (!finalProgram) return finalProgram.error();

    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    const auto tf = context.transferFunctionTexture();
    const int width = target.width();
    const int height = target.height();
    // The volume's local frame, as the ray caster (setRayUniforms).
    const Camera& camera = scene.camera;
    const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
    const glm::vec3 eye = toLocal * camera.eye;
    const glm::vec3 forward = toLocal * camera.forward();
    const glm::vec3 right = toLocal * camera.right();
    const glm::vec3 up = toLocal * camera.trueUp();
    const glm::vec3 box = scene.boxSize();
    float nearest = 1e30f;
    float farthest = -1e30f;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 c =
            (glm::vec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1) - 0.5f) * box;
        const float depth = glm::dot(c - eye, forward);
        nearest = std::min(nearest, depth);
        farthest = std::max(farthest, depth);
    }
    const float spacing = context.stepWorld();
    nearest = std::max(nearest, 1e-3f);
    // Counted in double and capped before any int conversion (SampleCount.h).
    const auto slices = static_cast<int>(sampleCount(farthest - nearest, spacing, MAX_SLICES));
    context.setStat("slices", slices);

    // Light and kernel.
    const bool occlusion = mShading != SliceShading::Plain;
    float tilt = 0.0f;
    // dos has a headlight (along the view), mdos the scene's light.
    const glm::vec3 toLight =
        mShading == SliceShading::DirectionalOcclusion ? scene.toLightLocal() : -forward;
    if (occlusion) {
        const float aperture = glm::radians(static_cast<float>(v.number("aperture")));
        const float requested = std::acos(std::clamp(glm::dot(toLight, -forward), -1.0f, 1.0f));
        const float limit = maxTilt(aperture);
        const bool clamped = requested > limit;
        tilt = std::min(requested, limit);
        // Light at the tilt limit or behind the view hemisphere: the cone
        // section would be a parabola or hyperbola; the kernel stays at the
        // limit and the frame says so.
        context.setStat("mdosTiltDegrees", glm::degrees(tilt));
        context.setStat("mdosRequestedTiltDegrees", glm::degrees(requested));
        context.setStat("mdosTiltClamped", clamped ? 1.0 : 0.0);
        const glm::vec2 projected(glm::dot(toLight, right), glm::dot(toLight, up));
        const KernelFalloff falloff =
            v.number("falloff") == 0.0 ? KernelFalloff::Linear : KernelFalloff::Gaussian;
        const int taps = static_cast<int>(v.number("kernelTaps"));
        const std::array<float, 7> kernelKey{tilt,
                                             aperture,
                                             projected.x,
                                             projected.y,
                                             spacing,
                                             static_cast<float>(falloff),
                                             static_cast<float>(taps)};
        const bool rebuild = mKernel.empty() || kernelKey != mKernelKey;
        if (rebuild) {
            mKernel = buildKernel(coneSection(spacing, aperture, tilt), projected, taps, falloff);
            mKernelKey = kernelKey;
        }
        context.setStat("mdosKernelRebuilt", rebuild ? 1.0 : 0.0);
        context.setStat("mdosKernelTaps", static_cast<double>(mKernel.size()));
    }

    const GlProgram& p = **program;
    setRayUniforms(p, context, target);
    p.set("uValueScale", (*scalar)->valueScale());
    p.set("uValueBias", (*scalar)->valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uOcclusion", occlusion ? 1 : 0);
    p.set("uAmbient", occlusion ? static_cast<float>(v.number("ambient")) : 0.0f);
    p.set("uLightColor", scene.light.color * scene.light.intensity);
    // The light crosses d / cos(tilt) of medium between two slices.
    p.set("uLightPathScale", 1.0f / std::cos(tilt));
    // Per slice the kernel is merged to the taps its pixel extent needs
    // (kernel size in texels: a sub-pixel kernel is one fetch); each merged
    // kernel is built once per frame and uploaded when it changes.
    const float tapSpacingPx = occlusion ? static_cast<float>(v.number("tapSpacing")) : 0.0f;
    const int gridTaps = occlusion ? static_cast<int>(v.number("kernelTaps")) : 0;
    glm::vec2 major(1.0f, 0.0f);
    float extentMajor = 0.0f;
    float extentMinor = 0.0f;
    if (occlusion) {
        const glm::vec2 projected(glm::dot(toLight, right), glm::dot(toLight, up));
        if (glm::length(projected) > 1e-6f) major = glm::normalize(projected);
        extentMajor = kernelExtent(mKernel, major);
        extentMinor = kernelExtent(mKernel, glm::vec2(-major.y, major.x));
    }
    std::map<std::pair<int, int>, std::vector<KernelTap>> merged;
    std::pair<int, int> uploaded{-1, -1};
    auto uploadFor = [&](float pixelsPerMm) {
        auto bins = [&](float extentMm) {
            if (tapSpacingPx <= 0.0f) return gridTaps;
            const int n = static_cast<int>(std::ceil(extentMm * pixelsPerMm / tapSpacingPx));
            return std::clamp(n, 1, gridTaps);
        };
        const std::pair<int, int> binCounts{bins(extentMajor), bins(extentMinor)};
        auto it = merged.find(binCounts);
        if (it == merged.end()) {
            const bool full = binCounts.first == gridTaps && binCounts.second == gridTaps;
            it = merged
                     .emplace(binCounts, full ? mKernel
                                              : reduceKernel(mKernel, major, binCounts.first,
                                                             binCounts.second))
                     .first;
        }
        if (binCounts != uploaded) {
            std::vector<glm::vec3> taps;
            for (const KernelTap& t : it->second)
                taps.push_back({t.offset.x, t.offset.y, t.weight});
            taps.resize(std::min<std::size_t>(taps.size(), MAX_KERNEL_TAPS));
            p.set("uTapCount", static_cast<int>(taps.size()));
            glProgramUniform3fv(p.id(), p.uniform("uTaps[0]"), static_cast<GLsizei>(taps.size()),
                                &taps[0].x);
            uploaded = binCounts;
        }
        return static_cast<int>(it->second.size());
    };
    if (!occlusion) p.set("uTapCount", 0);
    glBindTextureUnit(BINDING_VOLUME, (*scalar)->texture().id());
    glBindTextureUnit(BINDING_TRANSFER_FUNCTION, tf->texture().id());

    p.set("uPaperModel", occlusion && v.number("occlusionModel") == 1.0 ? 1 : 0);
    p.set("uSliceJitter", occlusion && v.flag("sliceJitter") ? 1.0f : 0.0f);
    p.set("uSliceSpacing", spacing);
    // Without the per-pixel slice shift every pass draws the same image.
    const bool stratified = occlusion && v.flag("sliceJitter");
    const int factor = stratified ? scene.settings.passFactor : 1;
    const int passes = occlusion ? static_cast<int>(v.number("passes")) * factor : 1;
    context.setStat("slicePasses", passes);
    if (stratified) noteStillRefinable(context);
    const bool orthographic = camera.projection == Projection::Orthographic;
    const float tanHalfFov = std::tan(glm::radians(camera.fovYDegrees) * 0.5f);
    const GlProgram& f = **finalProgram;
    // The range of the sweep this call draws, in steps: per pass each slice
    // in `bands` bands of rows (a slice too long for one turn), then the
    // pass's final image (so a sweep of no slices still draws one), also
    // counted `bands` steps of which the last draws it.
    const int bands = scene.sweep.whole() ? 1 : scene.sweep.bands;
    const int perPass = (slices + 1) * bands;
    const int steps = passes * perPass;
    const int first = scene.sweep.whole() ? 0 : std::min(scene.sweep.first, steps);
    int end = scene.sweep.whole() ? steps : first + std::min(scene.sweep.count, steps - first);
    Sweep whole;
    auto found = sweepFor(context, whole, passes, steps, first, end);
    if (!found) return found.error();
    Sweep& sweep = **found;
    SliceBuffers& b = *sweep.buffers;
    const auto output = [&] {
        if (sweep.accumulation) return sweep.accumulation->bindOutput(passes);
        target.bind();
        glDisable(GL_BLEND);
    };
    // A band of the frame (`slices` only, supportsTiles): every clear and draw
    // confined to its rows (GL rows count from the bottom).
    const BandScissor scissor(scene.rows, target);
    glDisable(GL_DEPTH_TEST);
    for (int step = first; step < end; ++step) {
        const int pass = step / perPass;
        const int k = step % perPass / bands;
        const int band = step % bands;
        if (bands > 1) glDisable(GL_SCISSOR_TEST);  // clears and final images are whole
        if (step == 0 && sweep.accumulation) sweep.accumulation->clear();
        if (k == 0 && band == 0) {
            const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
            glClearNamedFramebufferfv(b.framebuffer[0].id(), GL_COLOR, 0, zero);
            glClearNamedFramebufferfv(b.framebuffer[0].id(), GL_COLOR, 1, zero);
            sweep.current = 0;
        }
        if (k == slices) {  // the pass's final image, on its last step
            if (band + 1 < bands) continue;
            output();
            f.use();
            f.set("uBackground", scene.settings.background);
            glBindTextureUnit(BINDING_SLICE_COLOR, b.color[sweep.current].id());
            context.drawFullscreenTriangle();
            continue;
        }
        if ((k == 0 && band == 0) || step == first) {  // a pass begins, or this range does
            glDisable(GL_BLEND);
            glViewport(0, 0, width, height);
            p.use();
            p.set("uPassOffset", scene.settings.passStart(pass, passes));
        }
        if (bands > 1) {
            // Each pixel reads only the previous slice's buffers, complete
            // before this slice's first band: bands of a slice are exact.
            const auto rowAt = [&](int i) {
                return static_cast<int>(static_cast<std::int64_t>(height) * i / bands);
            };
            glEnable(GL_SCISSOR_TEST);
            glScissor(0, height - rowAt(band + 1), width, rowAt(band + 1) - rowAt(band));
        }
        const float depth = nearest + (static_cast<float>(k) + 0.5f) * spacing;
        const float pixelsPerMm = orthographic
                                      ? static_cast<float>(height) / camera.orthoHeight
                                      : static_cast<float>(height) / (2.0f * depth * tanHalfFov);
        p.set("uSliceDepth", depth);
        p.set("uPixelsPerMm", pixelsPerMm);
        if (occlusion) {
            const int taps = uploadFor(pixelsPerMm);
            if (band == 0) sweep.tapSum += taps;  // per slice, not per band
        }
        glBindFramebuffer(GL_FRAMEBUFFER, b.framebuffer[1 - sweep.current].id());
        glBindTextureUnit(BINDING_SLICE_COLOR, b.color[sweep.current].id());
        glBindTextureUnit(BINDING_SLICE_OCCLUSION, b.occlusion[sweep.current].id());
        context.drawFullscreenTriangle();
        if (band + 1 == bands) sweep.current = 1 - sweep.current;
    }
    if (bands > 1) glDisable(GL_SCISSOR_TEST);
    Status resolved;
    if (end == steps && sweep.accumulation) resolved = sweep.accumulation->resolve(context, target);
    glBindTextureUnit(BINDING_SLICE_COLOR, 0);
    glBindTextureUnit(BINDING_SLICE_OCCLUSION, 0);
    glUseProgram(0);
    sweep.next = end;
    context.noteSweep(steps, end);
    // Occlusion-buffer fetches per pixel and slice, averaged over the slices.
    if (end == steps && occlusion && slices > 0)
        context.setStat("mdosMeanTaps", sweep.tapSum / (slices * passes));
    if (end == steps) mSweeps.erase(context.requester());  // done: its targets go
    return resolved;
}

}  // namespace obscura
