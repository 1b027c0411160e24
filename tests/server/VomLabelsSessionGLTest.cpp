// Structure selection over the protocol against a real obscura-server:
// open_dataset with `labels` (demo:phantom-labels), vom with `structure`
// paints a halo around the selected structure only, and a label volume of
// other dims or an unknown id is refused (field `labels`) while the session
// keeps rendering.
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"

namespace obscura {
namespace {

using client::Client;
namespace p = protocol;
using test::SESSION_TIMEOUT;

class VomLabelsSessionGLTest : public test::ServerFixture {};

// The first frame reflecting input `seq`, decoded.
std::optional<client::RgbaImage> imageFor(Client& c, std::uint32_t seq) {
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(c);
        if (!frame) return std::nullopt;
        if (frame->header.inputSeq < seq) continue;
        auto image = client::decodeJpeg(frame->payload);
        EXPECT_TRUE(image.ok());
        if (!image.ok()) return std::nullopt;
        return *image;
    }
    return std::nullopt;
}

// Pixels where the red halo dominates (JPEG-tolerant).
int redPixels(const client::RgbaImage& image) {
    int red = 0;
    for (std::size_t i = 0; i + 3 < image.rgba.size(); i += 4)
        if (image.rgba[i] > 100 && image.rgba[i] > image.rgba[i + 1] + 60) ++red;
    return red;
}

p::SetMethod vom(int structure) {
    p::SetMethod m;
    m.name = "vom";
    m.parameters = {{"structure", structure},
                    {"haloWeight", 6.0},
                    {"haloSize", 6},
                    {"haloColor", {1.0, 0.0, 0.0}},
                    {"vicinityFactor", 0.0}};
    return m;
}

using test::nextError;

TEST_F(VomLabelsSessionGLTest, LabelsSelectAStructureAndBadLabelsAreRefused) {
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "demo:phantom:48", "demo:phantom-labels:48"});
    ASSERT_TRUE(c->waitMessage("dataset_opened", SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, 64, 64});
    c->send(test::orbit(30.0, 20.0, 120.0));

    // Structure 1 (the skull, which every ray reaching the head hits first)
    // gets a red halo around its silhouette; structure 9, a small inner
    // ellipsoid the skull hides, is never a first hit: no halo at all.
    auto skull = imageFor(*c, c->send(vom(1)));
    ASSERT_TRUE(skull);
    auto hidden = imageFor(*c, c->send(vom(9)));
    ASSERT_TRUE(hidden);
    const int skullRed = redPixels(*skull);
    EXPECT_GT(skullRed, 40) << "halo around the selected skull";
    EXPECT_LT(redPixels(*hidden), skullRed / 10) << "no halo for a hidden structure";

    // Labels of other dims: bad_value on `labels`, the session carries on.
    c->send(p::OpenDataset{0, "demo:phantom:48", "demo:phantom-labels:32"});
    auto mismatch = nextError(*c);
    ASSERT_TRUE(mismatch);
    EXPECT_EQ(mismatch->code, p::ErrorCode::BadValue);
    EXPECT_EQ(mismatch->field, "labels");
    EXPECT_NE(mismatch->message.find("do not match"), std::string::npos) << mismatch->message;
    c->send(p::OpenDataset{0, "demo:phantom:48", "no-such-labels"});
    auto unknown = nextError(*c);
    ASSERT_TRUE(unknown);
    EXPECT_EQ(unknown->code, p::ErrorCode::NotFound);
    EXPECT_EQ(unknown->field, "labels");
    auto still = imageFor(*c, c->send(vom(1)));
    ASSERT_TRUE(still);
    EXPECT_GT(redPixels(*still), skullRed / 2) << "the previous labels stay in use";
}

}  // namespace
}  // namespace obscura
