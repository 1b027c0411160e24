// Burned-in screenshot annotations (docs/mpr.md section 11): labels from
// the camera and the patient orientation, a scale bar only where one scale
// holds, no patient data, and pixels changed only inside the boxes drawn.
#include <cstring>
#include <set>

#include <gtest/gtest.h>

#include "obscura/render/ScreenshotAnnotation.h"
#include "render/annotate/BitmapFont.h"

namespace obscura {
namespace {

Scene ctScene(float azimuth) {
    auto volume = std::make_shared<Volume>(glm::ivec3(4, 4, 4), ScalarType::UInt8);
    volume->modality = "CT";  // placed in patient orientation (Scene::volumeToWorld)
    volume->name = "DOE^JOHN 12345";
    Scene scene;
    scene.volume = volume;
    scene.camera = Camera::orbit(azimuth, 0.0f, 2.6f, scene.boundingRadius());
    scene.viewport = {256, 256};
    scene.method = "phong";
    scene.transferFunction = *TransferFunction::load("ct-bone", {-1000.0, 2000.0});
    return scene;
}

// From the front (world +z is anterior), patient left is on the image's
// right, as radiologists read it; from the patient's left side anterior
// is on the left.
TEST(ScreenshotAnnotation, LabelsFollowTheCameraAndThePatientOrientation) {
    const ScreenshotAnnotations front = annotationsFor(ctScene(0.0f));
    EXPECT_EQ(front.left, "R");
    EXPECT_EQ(front.right, "L");
    EXPECT_EQ(front.top, "S");
    EXPECT_EQ(front.bottom, "I");
    const ScreenshotAnnotations side = annotationsFor(ctScene(90.0f));
    EXPECT_EQ(side.left, "A");
    EXPECT_EQ(side.right, "P");
    // An index axis flipped in the header flips the label.
    Scene flipped = ctScene(0.0f);
    auto volume = std::make_shared<Volume>(*flipped.volume);
    volume->direction = glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    flipped.volume = volume;
    EXPECT_EQ(annotationsFor(flipped).right, "L") << "volumeToWorld follows the direction";
}

TEST(ScreenshotAnnotation, MethodAndPresetButNoPatientData) {
    Scene scene = ctScene(0.0f);
    ScreenshotAnnotations a = annotationsFor(scene);
    ASSERT_EQ(a.lines.size(), 2u);
    EXPECT_EQ(a.lines[0], "PHONG");
    EXPECT_EQ(a.lines[1], "TF CT-BONE");
    for (const std::string& line : a.lines) {
        EXPECT_EQ(line.find("DOE"), std::string::npos);
        EXPECT_EQ(line.find("12345"), std::string::npos);
    }
    // A transfer function named like a file or a person is not written.
    scene.transferFunction =
        *TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)}, {1.0, glm::vec4(1.0f)}}, "DOE^JOHN");
    EXPECT_EQ(annotationsFor(scene).lines[1], "TF CUSTOM");
}

TEST(ScreenshotAnnotation, ScaleBarOnlyForOrthographicCameras) {
    Scene scene = ctScene(0.0f);
    EXPECT_EQ(annotationsFor(scene).mmPerPixel, 0.0);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 128.0f;
    EXPECT_DOUBLE_EQ(annotationsFor(scene).mmPerPixel, 0.5);
}

std::vector<std::uint8_t> gradient(int w, int h) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * w + x) * 4];
            p[0] = static_cast<std::uint8_t>(x);
            p[1] = static_cast<std::uint8_t>(y);
            p[2] = 128;
            p[3] = 255;
        }
    return rgba;
}

bool inAnyBox(const std::vector<PixelBox>& boxes, int x, int y) {
    for (const PixelBox& b : boxes)
        if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) return true;
    return false;
}

TEST(ScreenshotAnnotation, PixelsChangeOnlyInsideTheBoxesDrawn) {
    Scene scene = ctScene(0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 200.0f;
    const ScreenshotAnnotations a = annotationsFor(scene);
    const int w = 256, h = 256;
    const auto input = gradient(w, h);
    const AnnotatedImage out = drawAnnotations(input, w, h, a);
    ASSERT_EQ(out.rgba.size(), input.size());
    // 4 labels, the scale bar, its label and 2 lines.
    EXPECT_EQ(out.boxes.size(), 8u);
    long area = 0;
    for (const PixelBox& b : out.boxes) {
        EXPECT_TRUE(b.x0 >= 0 && b.y0 >= 0 && b.x1 <= w && b.y1 <= h);
        area += static_cast<long>(b.x1 - b.x0) * (b.y1 - b.y0);
    }
    EXPECT_LT(area, w * h / 10);
    int changed = 0, white = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 4;
            const bool differs = std::memcmp(&out.rgba[i], &input[i], 4) != 0;
            changed += differs;
            white += out.rgba[i] == 255 && out.rgba[i + 1] == 255 && out.rgba[i + 2] == 255;
            if (differs) {
                EXPECT_TRUE(inAnyBox(out.boxes, x, y)) << x << "," << y;
            }
        }
    EXPECT_GT(changed, 200);
    EXPECT_GT(white, 100);
    // The top label "S" is at the top edge's middle: white pixels there.
    bool topWhite = false;
    for (int y = 0; y < 16; ++y)
        for (int x = 120; x < 136; ++x) topWhite |= out.rgba[(y * w + x) * 4 + 1] == 255;
    EXPECT_TRUE(topWhite);
}

TEST(ScreenshotAnnotation, ItemsThatDoNotFitAreLeftOut) {
    ScreenshotAnnotations a;
    a.left = "RA";
    a.right = "LP";
    a.top = "S";
    a.bottom = "I";
    a.lines = {"EMISSION-ABSORPTION", "TF CT-SOFT-TISSUE"};
    a.mmPerPixel = 1.0;
    const auto input = gradient(24, 24);
    const AnnotatedImage out = drawAnnotations(input, 24, 24, a);
    for (std::size_t i = 0; i < out.boxes.size(); ++i) {
        const PixelBox& b = out.boxes[i];
        EXPECT_TRUE(b.x0 >= 0 && b.y0 >= 0 && b.x1 <= 24 && b.y1 <= 24);
        for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(b.overlaps(out.boxes[j]));
    }
    EXPECT_LT(out.boxes.size(), 8u);
    // A wrong-sized image comes back unchanged, with no boxes.
    const AnnotatedImage bad = drawAnnotations(input, 25, 24, a);
    EXPECT_EQ(bad.rgba, input);
    EXPECT_TRUE(bad.boxes.empty());
}

TEST(BitmapFont, EveryGlyphIsDistinctAndUnknownsAreQuestionMarks) {
    std::set<bitmap_font::Glyph> seen;
    const std::string all = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789m-.,:/%()=+_";
    for (char c : all) EXPECT_TRUE(seen.insert(bitmap_font::glyph(c)).second) << c;
    EXPECT_EQ(bitmap_font::glyph('p'), bitmap_font::glyph('P'));
    EXPECT_EQ(bitmap_font::glyph('#'), bitmap_font::glyph('\x7f'));
    EXPECT_NE(bitmap_font::glyph('#'), bitmap_font::glyph(' '));
}

}  // namespace
}  // namespace obscura
