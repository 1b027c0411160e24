// Meshes in the scene (docs/meshes.md): a mesh wall darkens a volume
// floor's AO and a volume wall a mesh floor's, both as the closed form of
// an opaque wall; a mesh in front hides the volume and an opaque volume
// hides a mesh behind it; a semi-transparent volume composites over a
// mesh; the transform moves it; voxelisation under a rotation leaves no
// gaps; bad instances get clear errors.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "GlTestSupport.h"
#include "obscura/render/MeshSource.h"
#include "obscura/render/StructureKey.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/ao/OpacityVolume.h"
#include "render/ao/TriangleMesh.h"

namespace obscura {
namespace {

using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::shapeVolume;
using test::sharedRenderer;
using test::stepTf;

// Looking down -z, orthographic, one pixel per voxel at 64 px (a 64^3
// volume of 1 mm voxels; local x = voxel x - 32).
Scene topScene(std::shared_ptr<const Volume> volume, const std::string& method) {
    return test::topDownScene(std::move(volume), method, stepTf(1.0f));
}

Scene aoScene(std::shared_ptr<const Volume> volume) {
    Scene scene = topScene(std::move(volume), "vao");
    scene.settings.stepVoxels = 0.1f;
    setParameter(scene, "output=ao");
    setParameter(scene, "blurRadius=0");
    setParameter(scene, "distance=12");
    setParameter(scene, "offset=1");
    setParameter(scene, "rays=64");
    setParameter(scene, "steps=24");
    return scene;
}

// demo:plate (1 x 1 x 0.05 about the origin) stretched onto the local box
// [lo, hi] (mm).
MeshInstance plate(glm::vec3 lo, glm::vec3 hi, glm::vec3 colour = glm::vec3(0.0f, 1.0f, 0.0f)) {
    auto instance = loadMeshInstance("demo:plate", glm::mat4(1.0f));
    EXPECT_TRUE(instance) << instance.message();
    const glm::vec3 size = hi - lo;
    glm::mat4 m(1.0f);
    m[0][0] = size.x;
    m[1][1] = size.y;
    m[2][2] = size.z / 0.05f;
    m[3] = glm::vec4(0.5f * (lo + hi), 1.0f);
    instance->transform = m;
    instance->colour = colour;
    return *instance;
}

double columnVisibility(const Frame& frame, int x) {
    double sum = 0.0;
    for (int y = 8; y < 56; ++y)
        sum += frame.rgba[(static_cast<std::size_t>(y) * frame.width + x) * 4];
    return sum / (48.0 * 255.0);
}

// V = (1 + d / R) / 2 at distance d < R from a tall opaque wall (VaoGLTest).
double creaseVisibility(double d, double radius) {
    return d >= radius ? 1.0 : 0.5 * (1.0 + d / radius);
}

glm::ivec4 pixel(const Frame& frame, int x, int y) {
    const std::uint8_t* p = &frame.rgba[(static_cast<std::size_t>(y) * frame.width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
}

TEST(VaoMeshSceneGLTest, AMeshWallDarkensTheVolumeFloorAsAVolumeWallWould) {
    // Volume floor z < 24; the wall x >= 40.5 is a mesh (its voxels start
    // at 40, whose trilinear face is at 40 as the volume wall's in VaoGLTest).
    Scene scene = aoScene(shapeVolume({64, 64, 64}, [](int, int, int z) { return z < 24; }));
    scene.meshes.push_back(plate({8.5f, -40.0f, -32.0f}, {20.0f, 40.0f, 40.0f}));
    const Frame frame = renderOk(scene);
    for (int x : {20, 30, 34, 37}) {
        const double d = 40.0 - (x + 0.5);
        EXPECT_NEAR(columnVisibility(frame, x), creaseVisibility(d, 12.0), 0.07) << "column " << x;
    }
    EXPECT_LT(columnVisibility(frame, 37), columnVisibility(frame, 30) - 0.1);
}

TEST(VaoMeshSceneGLTest, AVolumeWallDarkensAMeshFloor) {
    // Volume wall x >= 40 only; the floor (top at z = 23.5 voxels) is a mesh.
    Scene scene = aoScene(shapeVolume({64, 64, 64}, [](int x, int, int) { return x >= 40; }));
    scene.meshes.push_back(plate({-40.0f, -40.0f, -32.0f}, {40.0f, 40.0f, -8.5f}));
    const Frame frame = renderOk(scene);
    // The mesh's own voxels do not occlude it: the open floor is lit.
    EXPECT_GT(columnVisibility(frame, 12), 0.95);
    for (int x : {20, 30, 34, 37}) {
        const double d = 40.0 - (x + 0.5);
        EXPECT_NEAR(columnVisibility(frame, x), creaseVisibility(d, 12.0), 0.07) << "column " << x;
    }
    EXPECT_LT(columnVisibility(frame, 37), columnVisibility(frame, 30) - 0.1);

    // The same with cones: darker towards the wall too.
    scene.method = "vct";
    scene.parameters = {};
    setParameter(scene, "output=ao");
    setParameter(scene, "blurRadius=0");
    const Frame cones = renderOk(scene);
    EXPECT_GT(columnVisibility(cones, 12), 0.9);
    EXPECT_LT(columnVisibility(cones, 37), columnVisibility(cones, 20) - 0.1);
}

// An opaque red cube in the middle (voxels 16..47), shaded output.
Scene cubeScene(float tau) {
    Scene scene =
        topScene(shapeVolume({64, 64, 64},
                             [](int x, int y, int z) {
                                 return x >= 16 && x < 48 && y >= 16 && y < 48 && z >= 16 && z < 48;
                             }),
                 "vao");
    scene.transferFunction = stepTf(tau, glm::vec3(1.0f, 0.0f, 0.0f));
    setParameter(scene, "blurRadius=0");
    return scene;
}

// The same scene with an empty volume: the mesh alone.
Frame meshAlone(const Scene& scene) {
    Scene alone = scene;
    alone.volume = shapeVolume(
        {64, 64, 64}, [](int, int, int) { return false; }, "empty");
    alone.volumeId = 0xe;
    return renderOk(alone);
}

TEST(VaoMeshSceneGLTest, MeshesAndVolumeHideEachOtherByDepth) {
    const Frame cube = renderOk(cubeScene(1.0f));
    // In front (above the box), over the middle 16 px: the mesh as it is
    // alone there, the cube beside it.
    Scene front = cubeScene(1.0f);
    front.meshes.push_back(plate({-8.0f, -8.0f, 36.0f}, {8.0f, 8.0f, 37.0f}));
    const Frame a = renderOk(front);
    const Frame plateAlone = meshAlone(front);
    EXPECT_GT(pixel(a, 32, 32).g, 60);
    EXPECT_EQ(pixel(a, 32, 32), pixel(plateAlone, 32, 32));
    EXPECT_GT(pixel(a, 20, 20).r, 60);
    EXPECT_EQ(pixel(a, 20, 20), pixel(cube, 20, 20));

    // Behind the opaque cube and larger than the view: hidden where the
    // cube is, seen around it.
    Scene behind = cubeScene(1.0f);
    behind.meshes.push_back(plate({-40.0f, -40.0f, -38.0f}, {40.0f, 40.0f, -37.0f}));
    const Frame b = renderOk(behind);
    const Frame backAlone = meshAlone(behind);
    EXPECT_EQ(pixel(b, 32, 32), pixel(cube, 32, 32));
    EXPECT_EQ(pixel(b, 32, 32).g, 0);
    EXPECT_GT(pixel(b, 4, 4).g, 60);
    EXPECT_EQ(pixel(b, 4, 4), pixel(backAlone, 4, 4));

    // A mesh inside the cube, seen through semi-transparent material: the
    // volume in front composites over the mesh (both colours), the mesh
    // hides what lies behind it (less red than the cube alone).
    Scene inside = cubeScene(0.05f);
    const Frame alone = renderOk(inside);
    inside.meshes.push_back(plate({-8.0f, -8.0f, 0.0f}, {8.0f, 8.0f, 1.0f}));
    const Frame c = renderOk(inside);
    EXPECT_GT(pixel(c, 32, 32).g, 30);
    EXPECT_GT(pixel(c, 32, 32).r, 30);
    EXPECT_LT(pixel(c, 32, 32).r, pixel(alone, 32, 32).r - 10);
    EXPECT_EQ(pixel(c, 20, 20), pixel(alone, 20, 20));
}

// phong and emission-absorption composite meshes by depth too (no AO).
TEST(VaoMeshSceneGLTest, PlainRayCastsCompositeMeshesByDepth) {
    for (const char* method : {"phong", "emission-absorption"}) {
        Scene cube = cubeScene(1.0f);
        cube.method = method;
        cube.parameters = {};
        const Frame alone = renderOk(cube);
        Scene front = cube;
        front.meshes.push_back(plate({-8.0f, -8.0f, 36.0f}, {8.0f, 8.0f, 37.0f}));
        const Frame a = renderOk(front);
        EXPECT_GT(pixel(a, 32, 32).g, 60) << method;
        EXPECT_EQ(pixel(a, 32, 32), pixel(meshAlone(front), 32, 32)) << method;
        EXPECT_EQ(pixel(a, 20, 20), pixel(alone, 20, 20)) << method;
        Scene behind = cube;
        behind.meshes.push_back(plate({-40.0f, -40.0f, -38.0f}, {40.0f, 40.0f, -37.0f}));
        const Frame b = renderOk(behind);
        EXPECT_EQ(pixel(b, 32, 32), pixel(alone, 32, 32)) << method;
        EXPECT_GT(pixel(b, 4, 4).g, 60) << method;
    }
}

// Centre of the green pixels.
glm::dvec2 greenCentroid(const Frame& frame) {
    glm::dvec2 sum(0.0);
    double count = 0.0;
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x)
            if (pixel(frame, x, y).g > 30 && pixel(frame, x, y).r < pixel(frame, x, y).g / 2) {
                sum += glm::dvec2(x, y);
                count += 1.0;
            }
    return count > 0.0 ? sum / count : glm::dvec2(-1.0);
}

TEST(VaoMeshSceneGLTest, TheTransformMovesTheMesh) {
    Scene scene = cubeScene(1.0f);
    scene.meshes.push_back(plate({-30.0f, -30.0f, 36.0f}, {-20.0f, -20.0f, 37.0f}));
    const glm::dvec2 before = greenCentroid(renderOk(scene));
    scene.meshes[0].transform =
        glm::translate(glm::mat4(1.0f), glm::vec3(45.0f, 10.0f, 0.0f)) * scene.meshes[0].transform;
    const glm::dvec2 after = greenCentroid(renderOk(scene));
    ASSERT_GE(before.x, 0.0);
    ASSERT_GE(after.x, 0.0);
    // 1 px per mm; image rows run top down, local +y up.
    EXPECT_NEAR(after.x - before.x, 45.0, 1.0);
    EXPECT_NEAR(after.y - before.y, -10.0, 1.0);
}

TEST(VaoMeshSceneGLTest, VoxelisationUnderARotationLeavesNoGaps) {
    auto empty = shapeVolume({48, 48, 48}, [](int, int, int) { return false; });
    Scene scene = topScene(empty, "vao");
    // A 40 x 40 mm plate turned 30 degrees about x and 20 about y.
    MeshInstance instance = plate({-20.0f, -20.0f, -0.5f}, {20.0f, 20.0f, 0.5f});
    instance.transform = glm::rotate(glm::mat4(1.0f), glm::radians(20.0f), {0, 1, 0}) *
                         glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), {1, 0, 0}) *
                         instance.transform;
    instance.transform[3] = glm::vec4(1.3f, -0.7f, 2.1f, 1.0f);
    scene.meshes.push_back(instance);

    ProgramCache programs;
    auto volume = VolumeTexture::create(*empty);
    ASSERT_TRUE(volume) << volume.message();
    const auto table = TransferFunctionTexture::build(scene.transferFunction, 1.0);
    auto opacity =
        OpacityVolume::build(programs, **volume, *table, 1, false, scene.meshes, scene.boxSize());
    ASSERT_TRUE(opacity) << opacity.message();
    const glm::ivec3 d = (*opacity)->dims();
    std::vector<float> texels(static_cast<std::size_t>(d.x) * d.y * d.z);
    glGetTextureImage((*opacity)->texture().id(), 0, GL_RED, GL_FLOAT,
                      static_cast<GLsizei>(texels.size() * sizeof(float)), texels.data());
    auto at = [&](glm::ivec3 v) {
        return texels[(static_cast<std::size_t>(v.z) * d.y + v.y) * d.x + v.x];
    };
    // Every point on the plate's faces lies in a full voxel.
    const auto& corners = instance.mesh->corners;
    int samples = 0;
    int gaps = 0;
    for (std::size_t t = 0; t + 2 < corners.size(); t += 3)
        for (int i = 0; i <= 30; ++i)
            for (int j = 0; i + j <= 30; ++j) {
                const glm::vec3 m = corners[t] + (i / 30.0f) * (corners[t + 1] - corners[t]) +
                                    (j / 30.0f) * (corners[t + 2] - corners[t]);
                const glm::vec3 local = glm::vec3(instance.transform * glm::vec4(m, 1.0f));
                const glm::ivec3 v(glm::floor(local + 24.0f));
                ++samples;
                gaps += at(v) < 0.99f;
            }
    EXPECT_GT(samples, 5000);
    EXPECT_EQ(gaps, 0);
    // Conservative but tight: nothing further than a voxel's half diagonal
    // from the plate's slab (1 mm thick about its plane).
    const glm::vec3 normal = glm::normalize(glm::vec3(instance.transform * glm::vec4(0, 0, 1, 0)));
    const glm::vec3 centre(instance.transform[3]);
    int far = 0;
    int full = 0;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                if (at({x, y, z}) <= 0.0f) continue;
                ++full;
                const glm::vec3 local = glm::vec3(x, y, z) + 0.5f - 24.0f;
                far += std::abs(glm::dot(local - centre, normal)) > 0.5f + 0.87f;
            }
    EXPECT_GT(full, 1600);

    EXPECT_EQ(far, 0);
}

TEST(VaoMeshSceneGLTest, BadMeshesGetClearErrors) {
    glm::mat4 nan(1.0f);
    nan[1][2] = std::nanf("");
    EXPECT_FALSE(validateMeshTransform(nan));
    glm::mat4 singular(1.0f);
    singular[2][2] = 0.0f;
    EXPECT_NE(validateMeshTransform(singular).message().find("singular"), std::string::npos);
    glm::mat4 projective(1.0f);
    projective[0][3] = 0.5f;
    EXPECT_FALSE(validateMeshTransform(projective));
    EXPECT_TRUE(parseMeshTransform("1,2,3,4"));
    EXPECT_EQ((*parseMeshTransform("1,2,3,4"))[3], glm::vec4(1, 2, 3, 1));
    EXPECT_FALSE(parseMeshTransform("1,2,3"));
    EXPECT_FALSE(parseMeshTransform("1,2,x,4"));
    EXPECT_FALSE(parseMeshTransform("0,0,0,0"));  // scale 0: singular
    EXPECT_FALSE(loadMeshSource("demo:teapot"));
    EXPECT_FALSE(loadMeshSource("/nonexistent/implant.stl"));

    const std::filesystem::path root = std::filesystem::temp_directory_path() / "obscura-mesh-test";
    std::filesystem::create_directories(root);
    EXPECT_FALSE(resolveUnderRoot(root, "../etc/passwd"));
    EXPECT_FALSE(resolveUnderRoot(root, "/etc/passwd"));
    EXPECT_FALSE(resolveUnderRoot(root, "missing.stl"));
    {
        std::FILE* f = std::fopen((root / "truncated.stl").c_str(), "wb");
        ASSERT_NE(f, nullptr);
        const char header[90] = {};  // 84-byte header claiming 0 triangles, 6 bytes extra
        std::fwrite(header, 1, sizeof header, f);
        std::fclose(f);
    }
    auto resolved = resolveUnderRoot(root, "truncated.stl");
    ASSERT_TRUE(resolved) << resolved.message();
    EXPECT_FALSE(loadMeshSource(resolved->string()));
    std::filesystem::remove_all(root);

    // A method that does not draw meshes refuses them; bad opacity is refused.
    Scene scene = cubeScene(1.0f);
    scene.meshes.push_back(plate({-8.0f, -8.0f, 36.0f}, {8.0f, 8.0f, 37.0f}));
    scene.method = "dsat3d";
    scene.parameters = {};
    auto dsat3d = sharedRenderer().render(scene);
    ASSERT_FALSE(dsat3d);
    EXPECT_NE(dsat3d.message().find("does not draw meshes"), std::string::npos);
    scene.method = "vao";
    scene.meshes[0].opacity = 1.5f;
    EXPECT_FALSE(sharedRenderer().render(scene));
}

TEST(VaoMeshSceneGLTest, OpacityVolumeIsRebuiltWhenMeshesMoveNotWhenTheCameraDoes) {
    Scene scene = cubeScene(1.0f);
    scene.meshes.push_back(plate({-8.0f, -8.0f, 36.0f}, {8.0f, 8.0f, 37.0f}));
    auto keys = [&] {
        std::vector<std::string> list;
        for (const auto& e : sharedRenderer().cache().entries())
            if (structureKind(e.key) == "opacity" && e.key.find("/meshes=") != std::string::npos)
                list.push_back(e.key);
        return list;
    };
    sharedRenderer().cache().clear();
    renderOk(scene);
    ASSERT_EQ(keys().size(), 1u);
    scene.camera.eye = glm::vec3(10.0f, 0.0f, 100.0f);
    renderOk(scene);
    EXPECT_EQ(keys().size(), 1u);
    scene.meshes[0].colour = glm::vec3(1.0f, 0.0f, 1.0f);  // colour does not occlude
    renderOk(scene);
    EXPECT_EQ(keys().size(), 1u);
    scene.meshes[0].transform[3].x += 3.0f;
    renderOk(scene);
    EXPECT_EQ(keys().size(), 2u);
}

}  // namespace
}  // namespace obscura
