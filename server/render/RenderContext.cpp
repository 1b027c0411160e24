#include "obscura/render/RenderContext.h"

#include <algorithm>
#include <chrono>

#include "render/BrickGrid.h"
#include "render/CoreStructures.h"
#include "render/GradientBuild.h"
#include "render/GradientVolume.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"

namespace obscura {

Result<const GlProgram*> ProgramCache::get(std::initializer_list<ShaderStage> stages,
                                           std::span<const ShaderDefine> defines) {
    std::string key;
    for (const ShaderStage& s : stages) key += std::string(s.file) + "|";
    for (const ShaderDefine& d : defines) key += d.name + "=" + d.value + ";";
    auto it = mPrograms.find(key);
    if (it != mPrograms.end()) return &it->second;
    auto program = GlProgram::build(stages, defines);
    if (!program) return program.error();
    auto [inserted, ok] = mPrograms.emplace(key, std::move(*program));
    (void)ok;
    return &inserted->second;
}

RenderContext::RenderContext(const Scene& scene, StructureCache& cache, ProgramCache& programs)
    : mScene(scene), mCache(cache), mPrograms(programs) {}

float RenderContext::stepWorld() const {
    const glm::dvec3 spacing = mScene.volume ? mScene.volume->spacing : glm::dvec3(1.0);
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    return static_cast<float>(mScene.settings.stepVoxels * minSpacing);
}

void RenderContext::noteUse(const std::string& key, std::size_t bytes) {
    for (const StructureUse& u : mUsed)
        if (u.key == key) return;
    mUsed.push_back({key, bytes});
}

std::size_t RenderContext::usedBytes() const {
    std::size_t total = 0;
    for (const StructureUse& u : mUsed) total += u.bytes;
    return total;
}

Result<std::shared_ptr<VolumeTexture>> RenderContext::volumeTexture() {
    const std::string key = StructureKey(mScene, "scalar", core_structures::scalarVolume()).str();
    auto result = mCache.getOrBuild<VolumeTexture>(
        key, [&] { return VolumeTexture::create(*mScene.volume); });
    if (result) noteUse(key, (*result)->memoryBytes());
    return result;
}

Result<std::shared_ptr<GradientVolume>> RenderContext::gradientVolume() {
    const std::string key =
        StructureKey(mScene, "gradient", core_structures::gradientVolume()).str();
    auto result =
        mCache.getOrBuild<GradientVolume>(key, [&]() -> Result<std::shared_ptr<GradientVolume>> {
            auto scalar = volumeTexture();
            if (!scalar) return scalar.error();
            return GradientVolume::build(mPrograms, **scalar);
        });
    if (result) noteUse(key, (*result)->memoryBytes());
    return result;
}

Result<RenderContext::GradientInSteps> RenderContext::gradientVolumeInSteps(bool advance) {
    auto scalar = volumeTexture();
    if (!scalar) return scalar.error();
    const glm::ivec3 d = (*scalar)->dims();
    const auto voxels = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                        static_cast<std::size_t>(d.z);
    const float budgetMs = mScene.settings.structureBudgetMs;
    if (!(budgetMs > 0.0f) || voxels <= GRADIENT_STEPS_MIN_VOXELS) {
        auto whole = gradientVolume();
        if (!whole) return whole.error();
        return GradientInSteps{*whole, 1.0};
    }
    const std::string key =
        StructureKey(mScene, "gradient", core_structures::gradientVolume()).str();
    if (auto found = std::dynamic_pointer_cast<GradientVolume>(mCache.lookup(key))) {
        noteUse(key, found->memoryBytes());
        return GradientInSteps{found, 1.0};
    }
    // The build in progress is a structure of its own: it holds the whole
    // texture, so it counts against the budget, and it goes with the volume.
    const std::string buildKey = key + "/in-steps";
    auto build = std::dynamic_pointer_cast<GradientBuild>(mCache.lookup(buildKey));
    if (!build) {
        auto begun = GradientBuild::begin(**scalar);
        if (!begun) return begun.error();
        build = *begun;
        mCache.insert(buildKey, build);
    }
    if (advance) {
        const auto deadline = GradientBuild::Clock::now() +
                              std::chrono::duration_cast<GradientBuild::Clock::duration>(
                                  std::chrono::duration<double, std::milli>(budgetMs));
        if (Status s = build->advance(mPrograms, **scalar, deadline); !s) return s.error();
    }
    if (!build->done()) {
        noteUse(buildKey, build->memoryBytes());
        return GradientInSteps{nullptr, build->progress()};
    }
    auto finished = build->finish();
    mCache.erase(buildKey);
    mCache.insert(key, finished);
    noteUse(key, finished->memoryBytes());
    return GradientInSteps{finished, 1.0};
}

std::shared_ptr<BrickGrid> RenderContext::brickGrid() {
    const std::string key = StructureKey(mScene, "bricks", core_structures::brickMinMax()).str();
    auto result = mCache.getOrBuild<BrickGrid>(key, [&]() -> Result<std::shared_ptr<BrickGrid>> {
        return BrickGrid::build(*mScene.volume);
    });
    noteUse(key, (*result)->memoryBytes());
    return *result;
}

std::shared_ptr<TransferFunctionTexture> RenderContext::transferFunctionTexture() {
    return transferFunctionTextureFor(core_structures::transferFunctionTable(), stepRatio());
}

std::shared_ptr<TransferFunctionTexture> RenderContext::voxelStepTransferFunctionTexture() {
    return transferFunctionTextureFor(core_structures::referenceStepTransferFunctionTable(), 1.0);
}

std::shared_ptr<TransferFunctionTexture> RenderContext::transferFunctionTextureFor(
    const StructureDeclaration& declaration, double stepRatio) {
    // The reference-step table is not keyed by the step: its declaration
    // says so, and the key follows.
    const std::string key = StructureKey(mScene, "tf-table", declaration).step(stepRatio).str();
    auto result = mCache.getOrBuild<TransferFunctionTexture>(
        key, [&]() -> Result<std::shared_ptr<TransferFunctionTexture>> {
            return TransferFunctionTexture::build(mScene.transferFunction, stepRatio);
        });
    noteUse(key, (*result)->memoryBytes());
    return *result;
}

std::shared_ptr<OccupancyGrid> RenderContext::occupancyGrid() {
    // Zero opacity is zero at any step, so the step does not key this.
    const std::string key =
        StructureKey(mScene, "occupancy", core_structures::occupancyGrid()).str();
    auto result =
        mCache.getOrBuild<OccupancyGrid>(key, [&]() -> Result<std::shared_ptr<OccupancyGrid>> {
            const auto bricks = brickGrid();
            return OccupancyGrid::build(*bricks, transferFunctionTexture()->table());
        });
    noteUse(key, (*result)->memoryBytes());
    return *result;
}

void RenderContext::drawFullscreenTriangle() {
    if (!mEmptyVao) mEmptyVao = createVertexArray();
    glBindVertexArray(mEmptyVao.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
}

}  // namespace obscura
