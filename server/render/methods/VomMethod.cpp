#include "render/methods/VomMethod.h"

#include <algorithm>

#include "obscura/render/RenderContext.h"
#include "obscura/volume/LabelVolume.h"
#include "render/BandScissor.h"
#include "render/CoreStructures.h"
#include "render/LabelTexture.h"
#include "render/RaycastPass.h"
#include "render/GradientSource.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/sat/ScreenSat.h"

namespace obscura {
namespace {

glm::vec3 colourOf(const ParameterValues& v, std::string_view name) {
    const std::vector<double> c = v.components(name);
    return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

const StructureDeclaration& occlusionMapDeclaration() {
    static const StructureDeclaration d{
        "vicinity occlusion map (colour, 2D SAT of depth and count, ray depth)",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_CAMERA |
            INVALIDATED_BY_VIEWPORT | INVALIDATED_BY_LIGHT | INVALIDATED_BY_PARAMETERS |
            INVALIDATED_BY_STEP,
        "16 B/pixel, rebuilt every frame"};
    return d;
}

}  // namespace

const std::vector<ParameterSpec>& VomMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"threshold",
         ParameterType::Float,
         0.01,
         0.99,
         {0.5},
         {},
         "Accumulated opacity at which the ray writes the depth map (paper: 1.0)"},
        {"region",
         ParameterType::Int,
         1.0,
         64.0,
         {12.0},
         {},
         "Vicinity region half-size s in pixels: (2s+1)^2 pixels (paper: 5-12)"},
        {"vicinityFactor",
         ParameterType::Float,
         0.0,
         64.0,
         {6.0},
         {},
         "Eq. 7 factor on (avg - depth), depth in units of the volume's bounding diameter (0: "
         "no vicinity shading)"},
        {"contrast",
         ParameterType::Float,
         0.25,
         4.0,
         {1.0},
         {},
         "Power of the depth difference before the factor (1: Eq. 7 as written)"},
        {"vicinityColor",
         ParameterType::Color,
         0.0,
         1.0,
         {1.0, 1.0, 1.0},
         {},
         "Vicinity colour: white darkens, a non-grey colour tints"},
        {"combine",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"multiply", "subtract"},
         "F = RC (1 - dark colour), or Eq. 6 F = RC - dark colour"},
        {"haloSize", ParameterType::Int, 1.0, 64.0, {8.0}, {}, "Halo region half-size in pixels"},
        {"haloWeight",
         ParameterType::Float,
         0.0,
         16.0,
         {0.0},
         {},
         "Eq. 11 halo weight (0: no halos); the halo decays with N / area away from the object"},
        {"haloColor", ParameterType::Color, 0.0, 1.0, {0.0, 0.0, 0.0}, {}, "Halo colour"},
        {"halo3d",
         ParameterType::Bool,
         0.0,
         1.0,
         {0.0},
         {},
         "Also paint the halo inside the object where its depth map drops behind its "
         "neighbourhood (3D halos at depth discontinuities)"},
        {"halo3dJump",
         ParameterType::Float,
         0.001,
         0.5,
         {0.03},
         {},
         "Closeness drop (bounding-diameter units) that counts as a discontinuity"},
        {"selectMin",
         ParameterType::Float,
         0.0,
         1.0,
         {0.0},
         {},
         "Structure selection: lowest scalar f of a first hit kept in the depth map"},
        {"selectMax",
         ParameterType::Float,
         0.0,
         1.0,
         {1.0},
         {},
         "Structure selection: highest scalar f of a first hit kept in the depth map"},
        {"structure",
         ParameterType::Int,
         0.0,
         65535.0,
         {0.0},
         {},
         "Structure selection by the scene's label volume (--labels): the id whose first hits "
         "alone make the depth map, so halos surround it and are hidden where another "
         "structure is in front (0: off, the scalar range alone selects)"},
        {"lighting",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"emission", "phong"},
         "Ray-cast colour: unshaded TF colour (the reference's optical model) or Blinn-Phong"},
        // The ray's own scalar lookup (docs/methods/baselines.md "Reconstruction").
        reconstructionParameter(),
        gradientsParameter(),
    };
    return schema;
}

std::vector<StructureDeclaration> VomMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(occlusionMapDeclaration());
    list.push_back(core_structures::labelTexture());
    return list;
}

Status VomMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;

    // Scratch of this viewport size: rewritten every frame, kept in the
    // cache so its memory is reported and budgeted.
    const std::string key =
        StructureKey(scene, "vom-maps", occlusionMapDeclaration(), REWRITTEN_EACH_FRAME)
            .viewport(target.width(), target.height())
            .str();
    auto maps =
        context.cache().getOrBuild<ScreenSat>(key, [&]() -> Result<std::shared_ptr<ScreenSat>> {
            return ScreenSat::create(target.width(), target.height());
        });
    if (!maps) return maps.error();
    ScreenSat& sat = **maps;
    context.noteUse(key, sat.memoryBytes());

    // Structure selection by label: the id texture is built only here, and
    // kept while the labels stay the same.
    const int structure = static_cast<int>(v.number("structure"));
    std::shared_ptr<LabelTexture> labels;
    if (structure > 0) {
        if (!scene.labels)
            return makeError("vom: structure " + std::to_string(structure) +
                             " needs a label volume (--labels FILE, scene \"labels\")");
        if (Status s = checkLabelVolume(*scene.labels, *scene.volume); !s) return s;
        const std::string labelKey = StructureKey(scene, "labels", core_structures::labelTexture())
                                         .withHex("labels", scene.labelsId)
                                         .str();
        auto built = context.cache().getOrBuild<LabelTexture>(
            labelKey, [&] { return LabelTexture::create(*scene.labels); });
        if (!built) return built.error();
        labels = *built;
        context.noteUse(labelKey, labels->memoryBytes());
    }

    // Closeness 1 at the nearest point of the bounding sphere, 0 at its far side.
    const float radius = scene.boundingRadius();
    const float centreDistance = glm::dot(-scene.camera.eye, scene.camera.forward());
    RaycastExtension extension;
    extension.defines = {{"VOM_DEPTH", "1"}};
    if (labels) extension.defines.push_back({"VOM_LABELS", "1"});
    extension.bind = [&](const GlProgram& p) {
        glBindImageTexture(IMAGE_VOM_SAT, sat.sat().id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RG32UI);
        glBindImageTexture(IMAGE_VOM_RAY_DEPTH, sat.rayDepth().id(), 0, GL_FALSE, 0, GL_WRITE_ONLY,
                           GL_R32UI);
        p.set("uFirstHitThreshold", static_cast<float>(v.number("threshold")));
        p.set("uVomNear", std::max(centreDistance - radius, 0.0f));
        p.set("uVomSpan", 2.0f * radius);
        p.set("uVomSelect", glm::vec2(static_cast<float>(v.number("selectMin")),
                                      static_cast<float>(v.number("selectMax"))));
        if (labels) {
            glBindTextureUnit(BINDING_VOM_LABELS, labels->texture().id());
            p.set("uVomStructure", structure);
        }
    };
    // A band of the frame (Scene::rows): the shading reads regions of up to
    // `region` or `haloSize` pixels around each pixel, so the ray cast and
    // the SATs cover the band and that apron, and the shading the band
    // alone; integer SATs make the band's box sums the whole frame's exactly.
    const int height = target.height();
    const RowBand& band = scene.rows;
    const int apron = static_cast<int>(std::max(v.number("region"), v.number("haloSize"))) + 1;
    RowBand cast;  // whole
    if (!band.whole()) {
        cast = {std::max(0, band.begin - apron), std::min(height, band.end + apron)};
        extension.rows = cast;
    }
    const RaycastShading shading =
        v.number("lighting") == 1.0 ? RaycastShading::Phong : RaycastShading::None;
    if (Status s = drawRaycast(context, sat.color(), shading, PhongParameters{}, &extension); !s)
        return s;
    glBindImageTexture(IMAGE_VOM_RAY_DEPTH, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32UI);
    if (labels) glBindTextureUnit(BINDING_VOM_LABELS, 0);
    // GL rows count from the bottom.
    const int satFirst = cast.whole() ? 0 : height - cast.end;
    const int satRows = cast.whole() ? height : cast.end - cast.begin;
    if (Status s = sat.build(context.programs(), ScanSchedule::Auto, satFirst, satRows); !s)
        return s;

    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "vom_shade.frag"}});
    if (!program) return program.error();
    const GlProgram& p = **program;
    p.set("uVicinityRegion", static_cast<int>(v.number("region")));
    p.set("uVicinityFactor", static_cast<float>(v.number("vicinityFactor")));
    p.set("uContrastPower", static_cast<float>(v.number("contrast")));
    p.set("uVicinityColor", colourOf(v, "vicinityColor"));
    p.set("uSubtract", v.number("combine") == 1.0 ? 1 : 0);
    p.set("uHaloRegion", static_cast<int>(v.number("haloSize")));
    p.set("uHaloWeight", static_cast<float>(v.number("haloWeight")));
    p.set("uHaloColor", colourOf(v, "haloColor"));
    p.set("uHalo3d", v.flag("halo3d") ? 1 : 0);
    p.set("uHalo3dJump", static_cast<float>(v.number("halo3dJump")));
    glBindTextureUnit(BINDING_VOM_COLOR, sat.color().color().id());
    glBindTextureUnit(BINDING_VOM_SAT, sat.sat().id());
    glBindTextureUnit(BINDING_VOM_RAY_DEPTH, sat.rayDepth().id());
    target.bind();
    p.use();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    {
        const BandScissor scissor(band, target);
        context.drawFullscreenTriangle();
    }
    glUseProgram(0);
    return {};
}

}  // namespace obscura
