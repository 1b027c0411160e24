// Slice-plane outlines in the 3D view (Scene::planeOutlines, docs/mpr.md
// section 10): the outline of a plane clipped to the volume box is drawn
// where the camera's projection puts it, for every method, hidden behind
// an opaque volume and seen in front of it, nowhere else, and the same in
// bands of rows as drawn whole.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/render/PlaneOutline.h"
#include "render/overlay/PlaneOutlinePass.h"

namespace obscura {
namespace {

using test::renderOk;
using test::sharedRenderer;

constexpr int SIZE = 64;
constexpr int DIM = 32;  // 1 mm voxels: the box is [-16, 16]^3 in the local frame

// Filled: opaque inside a one-voxel empty border (a constant volume would
// have no value range to map the transfer function over).
std::shared_ptr<const Volume> cube(bool filled) {
    return test::shapeVolume({DIM, DIM, DIM}, [filled](int x, int y, int z) {
        auto in = [](int i) { return i >= 1 && i < DIM - 1; };
        return filled && in(x) && in(y) && in(z);
    });
}

// Looking at the box from above and the front-right (orthographic, 64 mm
// high): the horizontal plane y = 0 shows as a rhombus whose two near
// edges lie on the faces towards the camera and its far edges on the
// faces away from it.
Scene sceneOf(std::shared_ptr<const Volume> volume, const std::string& method) {
    Scene scene =
        test::topDownScene(std::move(volume), method, test::stepTf(1.0f, glm::vec3(0.5f)), SIZE);
    scene.camera = Camera::orbit(30.0f, 35.0f, 2.6f, scene.boundingRadius());
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 64.0f;
    scene.settings.jitter = false;
    return scene;
}

// The coronal plane through the centre (patient y = index y for these
// volumes: identity direction), through the real geometry code.
PlaneOutline coronalOutline(const Volume& volume) {
    auto geometry = VolumeGeometry::of(volume);
    EXPECT_TRUE(geometry);
    const ViewPlane plane =
        standardPlane(*geometry, ViewKind::Coronal, geometry->centre(), {64, 64});
    auto slice = SliceGeometry::of(plane, 4096);
    EXPECT_TRUE(slice);
    return {planeOutlineInVolume(*geometry, *slice), glm::vec3(1.0f, 0.0f, 0.0f)};
}

// Where a local point lands in the image (x right, y down from the top
// row, continuous pixel coordinates), by the orthographic projection of
// the ray cast, written out again here.
glm::dvec2 imagePixel(const Scene& scene, glm::vec3 p) {
    const glm::dvec3 d = glm::dvec3(p) - glm::dvec3(scene.camera.eye);
    const double half = scene.camera.orthoHeight * 0.5;
    const double u = glm::dot(d, glm::dvec3(scene.camera.right())) / half;  // aspect 1
    const double v = glm::dot(d, glm::dvec3(scene.camera.trueUp())) / half;
    return {(u * 0.5 + 0.5) * scene.viewport.x, (1.0 - (v * 0.5 + 0.5)) * scene.viewport.y};
}

double distanceToSegment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 e = b - a;
    const double s = std::clamp(glm::dot(p - a, e) / glm::dot(e, e), 0.0, 1.0);
    return glm::length(p - (a + s * e));
}

const std::uint8_t* pixelAt(const Frame& f, glm::dvec2 p) {
    const int x = static_cast<int>(std::floor(p.x));
    const int y = static_cast<int>(std::floor(p.y));
    return &f.rgba[(static_cast<std::size_t>(y) * f.width + x) * 4];
}

bool isRed(const std::uint8_t* px) {
    return px[0] > 150 && px[0] > px[1] + 80 && px[0] > px[2] + 80;
}

TEST(PlaneOutlineGLTest, CoronalPlaneOfABoxIsItsMiddleSquare) {
    auto volume = cube(false);
    const PlaneOutline outline = coronalOutline(*volume);
    ASSERT_EQ(outline.polygon.size(), 4u);
    for (const glm::vec3& v : outline.polygon) {
        EXPECT_NEAR(std::abs(v.x), 16.0f, 1e-4f);
        EXPECT_NEAR(v.y, 0.0f, 1e-4f);  // voxel centre 15.5 of 0..31 is the box centre
        EXPECT_NEAR(std::abs(v.z), 16.0f, 1e-4f);
    }
}

TEST(PlaneOutlineGLTest, PlaneOutsideTheBoxHasNoOutline) {
    auto volume = cube(false);
    auto geometry = VolumeGeometry::of(*volume);
    ASSERT_TRUE(geometry);
    const ViewPlane plane = standardPlane(*geometry, ViewKind::Axial,
                                          geometry->centre() + glm::dvec3(0, 0, 17), {8, 8});
    auto slice = SliceGeometry::of(plane, 4096);
    ASSERT_TRUE(slice);
    EXPECT_TRUE(planeOutlineInVolume(*geometry, *slice).empty());
}

// Every pixel within half a pixel of an edge is red, every pixel more than
// 3 px from all edges is exactly as without the outline, and without
// outlines nothing is red: the empty volume hides nothing.
TEST(PlaneOutlineGLTest, OutlineIsWhereTheProjectionPutsIt) {
    Scene scene = sceneOf(cube(false), "emission-absorption");
    const Frame plain = renderOk(scene);
    scene.planeOutlines = {coronalOutline(*scene.volume)};
    const Frame drawn = renderOk(scene);
    ASSERT_EQ(drawn.rgba.size(), plain.rgba.size());
    const auto& poly = scene.planeOutlines[0].polygon;
    int onEdge = 0;
    for (int y = 0; y < SIZE; ++y)
        for (int x = 0; x < SIZE; ++x) {
            const glm::dvec2 centre(x + 0.5, y + 0.5);
            double nearest = 1e30;
            for (std::size_t i = 0; i < poly.size(); ++i)
                nearest =
                    std::min(nearest, distanceToSegment(centre, imagePixel(scene, poly[i]),
                                                        imagePixel(scene, poly[(i + 1) % 4])));
            EXPECT_FALSE(isRed(pixelAt(plain, centre))) << x << "," << y;
            if (nearest <= 0.5) {
                ++onEdge;
                EXPECT_TRUE(isRed(pixelAt(drawn, centre))) << x << "," << y;
            }
            if (nearest > 3.0) {
                EXPECT_EQ(std::memcmp(pixelAt(drawn, centre), pixelAt(plain, centre), 4), 0)
                    << x << "," << y;
            }
        }
    EXPECT_GT(onEdge, 80);  // four edges of 20+ px each
}

// An opaque cube: the near edges show, the far ones (behind the cube) do not.
TEST(PlaneOutlineGLTest, FarEdgesAreHiddenBehindAnOpaqueVolume) {
    for (bool filled : {false, true}) {
        Scene scene = sceneOf(cube(filled), "phong");
        scene.planeOutlines = {coronalOutline(*scene.volume)};
        const Frame drawn = renderOk(scene);
        const glm::vec3 toCamera = glm::normalize(scene.camera.eye);
        const auto& poly = scene.planeOutlines[0].polygon;
        int near = 0, far = 0;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const glm::vec3 a = poly[i], b = poly[(i + 1) % poly.size()];
            const glm::vec3 mid = 0.5f * (a + b);
            // The face an edge lies on has its outward normal along the
            // edge's midpoint (a side face of the box at y = 0).
            const bool facing = glm::dot(glm::normalize(mid), toCamera) > 0.0f;
            const bool red = isRed(pixelAt(drawn, imagePixel(scene, mid)));
            (facing ? near : far) += 1;
            if (facing || !filled) {
                EXPECT_TRUE(red) << "edge " << i << " filled " << filled;
            } else {
                EXPECT_FALSE(red) << "edge " << i << " should be hidden";
            }
        }
        EXPECT_EQ(near, 2);
        EXPECT_EQ(far, 2);
    }
}

TEST(PlaneOutlineGLTest, EveryMethodShowsTheOutline) {
    for (const auto& method : sharedRenderer().methods()) {
        Scene scene = sceneOf(cube(false), std::string(method->name()));
        scene.viewport = {48, 48};
        scene.planeOutlines = {coronalOutline(*scene.volume)};
        const Frame drawn = renderOk(scene);
        if (drawn.rgba.empty()) continue;  // reported by renderOk
        const auto& poly = scene.planeOutlines[0].polygon;
        const glm::vec3 mid = 0.5f * (poly[0] + poly[1]);
        EXPECT_TRUE(isRed(pixelAt(drawn, imagePixel(scene, mid)))) << method->name();
    }
}

// The server draws long frames in bands (Scene::rows): the outline pixels
// are the same, to the bit, as in the frame drawn whole.
TEST(PlaneOutlineGLTest, BandsPutTogetherAreTheWholeFrame) {
    Scene scene = sceneOf(cube(true), "phong");
    scene.viewport = {72, 61};
    scene.planeOutlines = {coronalOutline(*scene.volume)};
    const Frame whole = renderOk(scene);
    std::vector<std::uint8_t> banded(whole.rgba.size(), 0);
    int row = 0;
    for (int h : {1, 20, 17, 23}) {
        scene.rows = {row, row + h};
        const Frame band = renderOk(scene);
        ASSERT_EQ(band.height, h);
        std::memcpy(banded.data() + static_cast<std::size_t>(row) * whole.width * 4,
                    band.rgba.data(), band.rgba.size());
        row += h;
    }
    EXPECT_EQ(banded, whole.rgba);
    int red = 0;
    for (std::size_t i = 0; i < whole.rgba.size(); i += 4) red += isRed(&whole.rgba[i]);
    EXPECT_GT(red, 40);
}

TEST(PlaneOutlineGLTest, BadOutlinesAreRefused) {
    Scene scene = sceneOf(cube(false), "phong");
    scene.planeOutlines = {PlaneOutline{{glm::vec3(0.0f), glm::vec3(1.0f)}, glm::vec3(1.0f)}};
    EXPECT_FALSE(sharedRenderer().render(scene));
    scene.planeOutlines = {coronalOutline(*scene.volume)};
    scene.planeOutlines[0].polygon[1].x = std::nanf("");
    EXPECT_FALSE(sharedRenderer().render(scene));
    scene.planeOutlines.assign(MAX_PLANE_OUTLINES + 1, coronalOutline(*scene.volume));
    EXPECT_FALSE(sharedRenderer().render(scene));
}

// Edges behind the eye of a perspective camera are cut at the near plane,
// and no vertex leaves a margin around the viewport.
TEST(PlaneOutlineGLTest, QuadsStayNearTheViewport) {
    Scene scene = sceneOf(cube(false), "phong");
    scene.camera.projection = Projection::Perspective;
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 5.0f);  // inside the box, looking at -z
    scene.camera.target = glm::vec3(0.0f);
    scene.planeOutlines = {coronalOutline(*scene.volume)};
    const std::vector<float> v = outlineQuadVertices(scene, 1.0f);
    ASSERT_FALSE(v.empty());
    for (std::size_t i = 0; i < v.size(); i += 11) {
        EXPECT_GE(v[i], -5.0f);
        EXPECT_LE(v[i], SIZE + 5.0f);
        EXPECT_GE(v[i + 1], -5.0f);
        EXPECT_LE(v[i + 1], SIZE + 5.0f);
    }
}

}  // namespace
}  // namespace obscura
