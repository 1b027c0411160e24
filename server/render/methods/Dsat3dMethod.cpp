#include "render/methods/Dsat3dMethod.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "render/GradientSource.h"
#include "render/RaycastPass.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/sat/DensitySat.h"
#include "render/sat/SatLevel.h"

namespace obscura {
namespace {

const StructureDeclaration& densitySatDeclaration() {
    static const StructureDeclaration d{
        "density summed-area table (a cell per 1, 2 or 4 voxels: tableResolution)",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_PARAMETERS,
        "4 B/cell (R32UI, sums mod 2^32), 1/8 or 1/64 of that at half or quarter resolution"};
    return d;
}

const StructureDeclaration& opacitySatDeclaration() {
    static const StructureDeclaration d{
        "opacity summed-area table (table=opacity: the TF's opacity per voxel, summed)",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "4 B/cell (R32UI, sums of 16-bit opacities mod 2^32), instead of the density table"};
    return d;
}

const StructureDeclaration& octantOpacityDeclaration() {
    // The octant path is the radius parameter when opacityOver=octant.
    static const StructureDeclaration d{
        "octant opacity table (TF over the octant path)",
        INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "16 KiB (R32F, 4096 entries)"};
    return d;
}

// Opacity(D) of Eq. 12 for every TF table entry, over a path of `path`
// voxels: 1 - (1 - a)^path with a the TF opacity per voxel. One R32F
// channel instead of the RGBA table, and the power taken here once per TF
// instead of per octant per pixel.
class OctantOpacityTable final : public GpuStructure {
  public:
    static std::shared_ptr<OctantOpacityTable> build(const std::vector<float>& opacity) {
        auto result = std::make_shared<OctantOpacityTable>();
        result->mTexture = createTexture(GL_TEXTURE_1D);
        const GLuint id = result->mTexture.id();
        glTextureStorage1D(id, 1, GL_R32F, TF_TABLE_SIZE);
        glTextureSubImage1D(id, 0, 0, TF_TABLE_SIZE, GL_RED, GL_FLOAT, opacity.data());
        glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        return result;
    }
    const GlTexture& texture() const { return mTexture; }
    std::size_t memoryBytes() const override { return TF_TABLE_SIZE * sizeof(float); }

  private:
    GlTexture mTexture;
};

// Opacity(f) over a path of `path` voxels per TF table entry: 1 - (1 - a)^path
// with a the TF opacity per voxel (Eq. 12's Opacity; path 1 is the paper's).
std::vector<float> opacityOverPath(const TransferFunction& tf, double path) {
    const std::vector<glm::vec4> perVoxel = tf.bake(TF_TABLE_SIZE, 1.0);
    std::vector<float> opacity(perVoxel.size());
    for (std::size_t i = 0; i < perVoxel.size(); ++i)
        opacity[i] = static_cast<float>(
            1.0 - std::pow(std::max(1.0 - static_cast<double>(perVoxel[i].a), 0.0), path));
    return opacity;
}

// table=opacity: the value the table sums for every quantised scalar q, its
// opacity in 1/65535. The TF coordinate of q and the table's linear
// interpolation between entries are those of the shader's aoOpacity().
SatValueMap opacityValueMap(const VolumeTexture& scalar, const std::vector<float>& opacity) {
    const int quantMax = scalar.internalFormat() == GL_R8 ? 255 : 65535;
    SatValueMap map;
    map.quantMax = 65535.0f;
    map.values.resize(static_cast<std::size_t>(quantMax) + 1);
    const double last = static_cast<double>(opacity.size() - 1);
    for (int q = 0; q <= quantMax; ++q) {
        const double f =
            static_cast<double>(q) / quantMax * scalar.valueScale() + scalar.valueBias();
        const double u = std::clamp(f, 0.0, 1.0) * last;
        const std::size_t i = static_cast<std::size_t>(std::min(std::floor(u), last - 1.0));
        const double t = u - static_cast<double>(i);
        const double a = (1.0 - t) * opacity[i] + t * opacity[i + 1];
        map.values[static_cast<std::size_t>(q)] =
            static_cast<std::uint32_t>(std::lround(std::clamp(a, 0.0, 1.0) * 65535.0));
    }
    return map;
}

// Octant edge per axis in voxels: r voxels of the smallest spacing, so the
// octants are cubes in mm (fewer voxels along thick slices), or r voxels on
// every axis (`voxelEdges`, the paper's form).
glm::ivec3 octantEdges(const Volume& volume, int radius, bool voxelEdges) {
    if (voxelEdges) return glm::ivec3(radius);
    const glm::dvec3 s = volume.spacing;
    const double smallest = std::min({s.x, s.y, s.z});
    glm::ivec3 edges;
    for (int k = 0; k < 3; ++k)
        edges[k] = std::max(1, static_cast<int>(std::lround(radius * smallest / s[k])));
    return edges;
}

// The table's build from the full-resolution scalar texture (factor 1,
// valueMap null for the density table), or from its coarse source.
Result<std::shared_ptr<DensitySat>> buildTable(const Scene& scene, const VolumeTexture& scalar,
                                               int factor, const SatValueMap* valueMap) {
    if (factor == 1)
        return DensitySat::build(scalar, SatBuildPath::Auto, ScanSchedule::Auto, valueMap);
    const std::vector<std::uint32_t> values =
        valueMap != nullptr ? valueMap->values : densityValuesOf(scalar);
    auto source = coarseSatSource(*scene.volume, scalar, factor, values);
    if (!source) return source.error();
    return DensitySat::build(**source);
}

// The table the scene's `table` parameter asks for (only that one is built)
// and its cache key, at `factor` voxels per cell. table=opacity sums each
// voxel's opacity over `path`: one entry per volume and factor, rewritten
// when the TF or the path changes, so a TF drag does not fill the cache
// with stale tables.
Result<std::shared_ptr<DensitySat>> summedAreaTable(RenderContext& context,
                                                    const VolumeTexture& scalar, bool opacityTable,
                                                    double path, int factor, std::string& key) {
    const Scene& scene = context.scene();
    if (!opacityTable) {
        key = Dsat3dMethod::densitySatKey(scene, factor);
        return context.cache().getOrBuild<DensitySat>(
            key, [&] { return buildTable(scene, scalar, factor, nullptr); });
    }
    constexpr unsigned rewritten = INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS;
    key = StructureKey(scene, "dsat3d-opacity-sat", opacitySatDeclaration(), rewritten)
              .with("factor", factor)
              .str();
    const std::uint64_t inputs =
        scene.transferFunction.hash() ^ (std::hash<double>{}(path)*0x9E3779B97F4A7C15ull);
    auto cached = std::dynamic_pointer_cast<DensitySat>(context.cache().lookup(key));
    if (cached && cached->inputsKey() == inputs) return cached;
    const SatValueMap map = opacityValueMap(scalar, opacityOverPath(scene.transferFunction, path));
    auto built = buildTable(scene, scalar, factor, &map);
    if (!built) return built.error();
    (*built)->setInputsKey(inputs);
    context.cache().insert(key, *built);
    return built;
}

// Voxels per table cell: tableResolution, or with auto the finest that fits
// the budget (SatLevel.h).
int tableFactor(const ParameterValues& v, glm::ivec3 dims, std::size_t budgetBytes) {
    const int choice = static_cast<int>(v.number("tableResolution"));
    if (choice == 1) return 1;
    if (choice == 2) return 2;
    if (choice == 3) return 4;
    return satTableFactor(dims, budgetBytes);
}

}  // namespace

const std::vector<ParameterSpec>& Dsat3dMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"radius",
         ParameterType::Int,
         1.0,
         static_cast<double>(DensitySat::MAX_EXACT_EDGE),
         {12.0},
         {},
         "Octant edge r in voxels of the smallest spacing (the cube of 8 octants spans 2r); at "
         "most 40 keeps 16-bit box sums exact in 32 bits"},
        {"octantShape",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"isotropic", "voxels"},
         "Octant edges of one length in mm (r voxels of the smallest spacing, fewer voxels along "
         "thick slices, as reference-ao's radius), or r voxels on every axis (the paper; on "
         "anisotropic data the octants reach several times further along thick slices)"},
        {"octantFaces",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"continuous", "voxel", "continuous-all"},
         "Along the thick axis of anisotropic data (on every axis of a half or quarter "
         "resolution table), octant faces that follow the shaded point continuously (two "
         "lattices blended: 54 table fetches instead of 27; 8 and 216 on every axis), or "
         "snapped to voxel faces (the paper; steps at every slice), or continuous on every "
         "axis (8 lattices: 216 fetches)"},
        {"table",
         ParameterType::Enum,
         0.0,
         0.0,
         {1.0},
         {"density", "opacity"},
         "What the summed-area table sums: the scalar (the paper: built once per volume, the "
         "TF applied to each octant's mean density, which blotches where that mean crosses a "
         "steep TF ramp) or the TF's opacity per voxel (each octant's mean opacity; rebuilt "
         "on every TF change)"},
        {"strength", ParameterType::Float, 0.0, 1.0, {1.0}, {}, "k: darkening at full occlusion"},
        {"minDark",
         ParameterType::Float,
         0.0,
         0.95,
         {0.0},
         {},
         "Eq. 13 minimum dark: occlusion below it does not darken"},
        {"opacityOver",
         ParameterType::Enum,
         0.0,
         0.0,
         {1.0},
         {"voxel", "octant"},
         "Opacity(D_i) of Eq. 12: the TF opacity per voxel (the paper), or over a path of one "
         "octant edge r through the mean density, 1 - (1 - a)^r"},
        {"octants",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"all", "normal-facing"},
         "Average Opacity(D_i) over all 8 octants (Eq. 12), or weight each by the cosine "
         "between its diagonal and the outward normal of the octant averages (octants behind "
         "the surface do not count)"},
        {"combine",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"multiply", "subtract"},
         "F = RC (1 - dark colour) (visibility modulates the composited colour, as the "
         "reference), or Eq. 14 F = RC - dark colour"},
        {"color",
         ParameterType::Color,
         0.0,
         1.0,
         {1.0, 1.0, 1.0},
         {},
         "Vicinity colour: white darkens, a non-grey colour tints"},
        {"threshold",
         ParameterType::Float,
         0.01,
         0.99,
         {0.5},
         {},
         "Accumulated opacity that marks the first hit, where occlusion is evaluated"},
        {"lighting",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"emission", "phong"},
         "Composite unshaded TF colour (the reference's optical model) or Blinn-Phong with the "
         "phong method's defaults"},
        {"tableResolution",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"auto", "full", "half", "quarter"},
         "Summed-area table cells of 1, 2 or 4 voxels per edge (the octant edges in cells "
         "follow), or auto: the finest whose table fits a quarter of the GPU budget"},
        reconstructionParameter(),
        gradientsParameter(),
    };
    return schema;
}

std::string Dsat3dMethod::densitySatKey(const Scene& scene, int factor) {
    return StructureKey(scene, "density-sat", densitySatDeclaration()).with("factor", factor).str();
}

std::vector<StructureDeclaration> Dsat3dMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(densitySatDeclaration());
    list.push_back(opacitySatDeclaration());
    list.push_back(octantOpacityDeclaration());
    return list;
}

Status Dsat3dMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;

    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    const int radius = static_cast<int>(v.number("radius"));
    // Eq. 12's Opacity is the TF's per-voxel opacity, whatever the ray
    // step, optionally over the octant edge (opacityOver=octant).
    const double path = v.number("opacityOver") == 1.0 ? radius : 1.0;
    const bool opacityTable = v.number("table") == 1.0;
    const int factor = tableFactor(v, scene.volume->dims, context.cache().budgetBytes());
    std::string satKey;
    auto sat = summedAreaTable(context, **scalar, opacityTable, path, factor, satKey);
    if (!sat) return sat.error();
    context.noteUse(satKey, (*sat)->memoryBytes());
    context.setStat("satTableFactor", factor);
    context.setStat("satBuildMs", (*sat)->buildMs());
    const auto& steps = (*sat)->stepMs();
    static const char* const cpuSteps[] = {"satReadbackMs", "satScanMs", "satUploadMs"};
    static const char* const gpuSteps[] = {"satPassXMs", "satPassYMs", "satPassZMs"};
    if ((*sat)->path() == SatBuildPath::Cpu)
        for (std::size_t i = 0; i < 3; ++i) context.setStat(cpuSteps[i], steps[i]);
    else
        for (std::size_t i = 0; i < 3; ++i) context.setStat(gpuSteps[i], steps[i]);

    const std::string tfKey =
        StructureKey(scene, "dsat3d-octant-opacity", octantOpacityDeclaration())
            .with("path", path)
            .str();
    auto aoOpacity = context.cache().getOrBuild<OctantOpacityTable>(
        tfKey, [&]() -> Result<std::shared_ptr<OctantOpacityTable>> {
            return OctantOpacityTable::build(opacityOverPath(scene.transferFunction, path));
        });
    if (!aoOpacity) return aoOpacity.error();
    context.noteUse(tfKey, (*aoOpacity)->memoryBytes());
    // Octant edges in table cells: the same extent in voxels, rounded.
    const glm::ivec3 voxelEdges =
        octantEdges(*scene.volume, radius, v.number("octantShape") == 1.0);
    const glm::ivec3 edges = glm::max(
        glm::ivec3(glm::round(glm::vec3(voxelEdges) / static_cast<float>(factor))), glm::ivec3(1));
    const double boxVoxels = static_cast<double>(edges.x) * edges.y * edges.z;
    const std::vector<double> colour = v.components("color");
    RaycastExtension extension;
    extension.defines = {{"SHADING_DSAT3D", "1"}};
    if (opacityTable) extension.defines.push_back({"DSAT3D_OPACITY_TABLE", "1"});
    // Continuous faces follow the shaded point wherever the table's lattice
    // is coarser than a voxel: along the thick axis, or on every axis of a
    // coarse table, whose faces would otherwise step every 2 or 4 voxels
    // (terraces on CT_pitch at a quarter; docs/methods/dsat3d.md).
    const int faces = static_cast<int>(v.number("octantFaces"));
    const bool lerpAll = faces == 2 || (faces == 0 && factor > 1);
    const int lerpAxis = faces == 0 && !lerpAll ? thickAxis(*scene.volume) : -1;
    if (lerpAll)
        extension.defines.push_back({"DSAT3D_LERP_ALL", "1"});
    else if (lerpAxis >= 0)
        extension.defines.push_back({"DSAT3D_LERP_AXIS", std::to_string(lerpAxis)});
    extension.bind = [&](const GlProgram& p) {
        glBindImageTexture(IMAGE_SAT, (*sat)->texture().id(), 0, GL_TRUE, 0, GL_READ_ONLY,
                           GL_R32UI);
        glBindTextureUnit(BINDING_AO_TRANSFER_FUNCTION, (*aoOpacity)->texture().id());
        // The Phong variant samples the gradient volume and never sets the
        // scalar mapping; the octant means need it either way.
        p.set("uValueScale", (*scalar)->valueScale());
        p.set("uValueBias", (*scalar)->valueBias());
        p.set("uSatDims", (*sat)->dims());
        p.set("uAoRadius", edges);
        p.set("uSatQuantMax", (*sat)->quantMax());
        p.set("uInvOctantVoxels", static_cast<float>(1.0 / boxVoxels));
        p.set("uAoMinDark", static_cast<float>(std::min(v.number("minDark"), 0.95)));
        p.set("uAoStrength", static_cast<float>(v.number("strength")));
        p.set("uAoColor", glm::vec3(static_cast<float>(colour[0]), static_cast<float>(colour[1]),
                                    static_cast<float>(colour[2])));
        p.set("uAoNormalWeighted", v.number("octants") == 1.0 ? 1 : 0);
        p.set("uAoSubtract", v.number("combine") == 1.0 ? 1 : 0);
        p.set("uFirstHitThreshold", static_cast<float>(v.number("threshold")));
    };
    const RaycastShading shading =
        v.number("lighting") == 1.0 ? RaycastShading::Phong : RaycastShading::None;
    Status status = drawRaycast(context, target, shading, PhongParameters{}, &extension);
    glBindImageTexture(IMAGE_SAT, 0, 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
    return status;
}

}  // namespace obscura
