#include "obscura/render/StructureKey.h"

#include <gtest/gtest.h>

#include "obscura/render/StructureCache.h"

namespace obscura {
namespace {

constexpr unsigned ALL_FLAGS[] = {INVALIDATED_BY_VOLUME,   INVALIDATED_BY_TRANSFER_FUNCTION,
                                  INVALIDATED_BY_LIGHT,    INVALIDATED_BY_CAMERA,
                                  INVALIDATED_BY_VIEWPORT, INVALIDATED_BY_STEP};

Scene baseScene() {
    Scene scene;
    scene.volumeId = 0x1234;
    scene.transferFunction =
        *TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)}, {1.0, glm::vec4(1.0f)}});
    return scene;
}

// `scene` with the part `flag` stands for changed.
Scene changed(Scene scene, unsigned flag) {
    switch (flag) {
        case INVALIDATED_BY_VOLUME:
            scene.volumeId += 1;
            break;
        case INVALIDATED_BY_TRANSFER_FUNCTION:
            scene.transferFunction =
                *TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)}, {1.0, glm::vec4(0.5f)}});
            break;
        case INVALIDATED_BY_LIGHT:
            scene.light.intensity = 2.0f;
            break;
        case INVALIDATED_BY_CAMERA:
            scene.camera.eye.x += 1.0f;
            break;
        case INVALIDATED_BY_VIEWPORT:
            scene.viewport.x += 1;
            break;
        case INVALIDATED_BY_STEP:
            scene.settings.stepVoxels *= 2.0f;
            break;
        default:
            ADD_FAILURE() << "flag " << flag;
    }
    return scene;
}

std::string keyOf(const Scene& scene, const StructureDeclaration& d) {
    StructureKey key(scene, "thing", d);
    if (d.invalidatedBy & INVALIDATED_BY_PARAMETERS) key.with("p", 1.0);
    return key.str();
}

// Every declaration of every built-in method: a change of what a flag stands
// for keys another entry exactly when the declaration names the flag.
TEST(StructureKey, FollowsEveryDeclaredFlagOfEveryMethod) {
    const Scene scene = baseScene();
    int declarations = 0;
    for (const auto& method : createBuiltinMethods()) {
        for (const StructureDeclaration& d : method->structures()) {
            ++declarations;
            const std::string key = keyOf(scene, d);
            for (unsigned flag : ALL_FLAGS) {
                const bool declared = (d.invalidatedBy & flag) != 0;
                EXPECT_EQ(keyOf(changed(scene, flag), d) != key, declared)
                    << method->name() << " / " << d.name << " / flag " << flag << ": " << key;
            }
            const std::string prefix = StructureKey::volumePrefix(scene.volumeId);
            EXPECT_EQ(key.starts_with(prefix), (d.invalidatedBy & INVALIDATED_BY_VOLUME) != 0)
                << key;
        }
    }
    EXPECT_GT(declarations, 40);
}

TEST(StructureKey, ParametersKeyTheEntry) {
    const Scene scene = baseScene();
    const StructureDeclaration d{"x", INVALIDATED_BY_VOLUME | INVALIDATED_BY_PARAMETERS, ""};
    EXPECT_NE(StructureKey(scene, "x", d).with("factor", 1.0).str(),
              StructureKey(scene, "x", d).with("factor", 2.0).str());
}

TEST(StructureKey, RewrittenInPlaceFlagsDoNotKey) {
    const Scene scene = baseScene();
    const StructureDeclaration d{
        "scratch", INVALIDATED_BY_CAMERA | INVALIDATED_BY_VIEWPORT | INVALIDATED_BY_LIGHT, ""};
    const auto key = [&](const Scene& s) {
        return StructureKey(s, "scratch", d, REWRITTEN_EACH_FRAME).str();
    };
    EXPECT_EQ(key(changed(scene, INVALIDATED_BY_CAMERA)), key(scene));
    EXPECT_EQ(key(changed(scene, INVALIDATED_BY_LIGHT)), key(scene));
    EXPECT_NE(key(changed(scene, INVALIDATED_BY_VIEWPORT)), key(scene));
}

TEST(StructureKey, KindIsReadBackFromTheKey) {
    const Scene scene = baseScene();
    const StructureDeclaration volumeBound{"v", INVALIDATED_BY_VOLUME, ""};
    const StructureDeclaration tfBound{"t", INVALIDATED_BY_TRANSFER_FUNCTION, ""};
    EXPECT_EQ(structureKind(StructureKey(scene, "gradient", volumeBound).str()), "gradient");
    EXPECT_EQ(structureKind(StructureKey(scene, "tf-table", tfBound).str()), "tf-table");
    EXPECT_EQ(structureKind("volume/short/x"), "other");
    EXPECT_EQ(structureKind(""), "other");
}

struct FakeStructure : GpuStructure {
    explicit FakeStructure(std::size_t b) : bytes(b) {}
    std::size_t memoryBytes() const override { return bytes; }
    std::size_t bytes;
};

TEST(StructureCacheBudget, EvictsUnderATinyBudgetAndReportsBytesByKind) {
    Scene scene = baseScene();
    const StructureDeclaration d{"v", INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION, ""};
    StructureCache cache(1000);
    cache.setBudgetBytes(300);  // tiny: three 100-byte structures at most
    for (int i = 0; i < 5; ++i) {
        scene.volumeId = static_cast<std::uint64_t>(i);
        cache.insert(StructureKey(scene, "gradient", d).str(),
                     std::make_shared<FakeStructure>(100));
    }
    cache.insert(StructureKey(scene, "scalar", d).str(), std::make_shared<FakeStructure>(50));
    EXPECT_LE(cache.totalBytes(), 300u);
    const auto byKind = cache.bytesByKind();
    EXPECT_EQ(byKind.at("scalar"), 50u);
    EXPECT_EQ(byKind.at("gradient"), 200u);  // the two most recent of five
    const StructureCacheStats stats = cache.stats();
    EXPECT_EQ(stats.evictions, 3u);  // two gradients, then one more for the scalar
    EXPECT_EQ(stats.budgetBytes, 300u);
    EXPECT_EQ(stats.residentBytes, 250u);
    scene.volumeId = 0;  // the least recently used: evicted first
    EXPECT_EQ(cache.lookup(StructureKey(scene, "gradient", d).str()), nullptr);
    scene.volumeId = 4;
    EXPECT_NE(cache.lookup(StructureKey(scene, "gradient", d).str()), nullptr);
    EXPECT_EQ(cache.stats().hits, 1u);
    EXPECT_EQ(cache.stats().misses, 1u);
    // Lowering the budget evicts at once.
    cache.setBudgetBytes(60);
    EXPECT_LE(cache.totalBytes(), 60u);
}

TEST(StructureCacheBudget, ErasesTheStructuresOfAClosedVolume) {
    StructureCache cache;
    Scene open = baseScene();
    Scene closed = baseScene();
    closed.volumeId = 99;
    const StructureDeclaration d{"v", INVALIDATED_BY_VOLUME, ""};
    const StructureDeclaration tf{"t", INVALIDATED_BY_TRANSFER_FUNCTION, ""};
    auto openVolume = std::make_shared<const Volume>();
    auto closedVolume = std::make_shared<const Volume>();
    cache.noteVolume(open.volumeId, openVolume);
    cache.noteVolume(closed.volumeId, closedVolume);
    cache.insert(StructureKey(open, "scalar", d).str(), std::make_shared<FakeStructure>(1));
    cache.insert(StructureKey(closed, "scalar", d).str(), std::make_shared<FakeStructure>(1));
    cache.insert(StructureKey(closed, "gradient", d).str(), std::make_shared<FakeStructure>(1));
    cache.insert(StructureKey(closed, "tf-table", tf).str(), std::make_shared<FakeStructure>(1));
    EXPECT_EQ(cache.releaseClosedVolumes(), 0u);  // both still held
    closedVolume.reset();
    EXPECT_EQ(cache.releaseClosedVolumes(), 1u);
    EXPECT_EQ(cache.entries().size(), 2u);  // the open volume's and the TF's
    EXPECT_NE(cache.lookup(StructureKey(open, "scalar", d).str()), nullptr);
    EXPECT_EQ(cache.lookup(StructureKey(closed, "gradient", d).str()), nullptr);
}

}  // namespace
}  // namespace obscura
