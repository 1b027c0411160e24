// pick against a real obscura-server: the phantom seen head-on with a TF
// that only shows the skull, so the centre pixel's ray must stop at the
// skull's front surface (Shepp-Logan outer ellipsoid, semi-axis c = 0.9 of
// the half-extent along z).
#include <algorithm>
#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using client::Client;
namespace p = protocol;
using test::SESSION_TIMEOUT;

class PickGLTest : public test::ServerFixture {};

std::optional<p::ServerMessage> pickAt(Client& c, std::uint32_t x, std::uint32_t y) {
    const std::uint32_t seq = c.send(p::Pick{0, x, y});
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(SESSION_TIMEOUT);
        if (!item) break;
        auto* m = std::get_if<p::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* r = std::get_if<p::PickResult>(m); r && r->seq == seq) return *m;
        if (auto* e = std::get_if<p::ErrorMessage>(m); e && e->seq == seq) return *m;
    }
    return std::nullopt;
}

// Opaque above 30% of the value range: only skull-level voxels (the
// phantom's skull is 1.0 -> 255, the brain 0.2 -> 51).
p::SetTransferFunction skullOnly() {
    p::SetTransferFunction tf;
    tf.points = {
        {0.0, {1, 1, 1, 0}}, {0.3, {1, 1, 1, 0}}, {0.31, {1, 1, 1, 1}}, {1.0, {1, 1, 1, 1}}};
    return tf;
}

TEST_F(PickGLTest, CentrePixelHitsTheSkullFrontAndCornerMisses) {
    auto c = test::openSmallPhantom(*server);
    c->send(skullOnly());
    c->send(test::orbit(0.0, 0.0, 90.0));  // eye on +z, looking at the centre

    auto centre = pickAt(*c, 32, 32);
    ASSERT_TRUE(centre);
    ASSERT_TRUE(std::holds_alternative<p::PickResult>(*centre));
    const auto& hit = std::get<p::PickResult>(*centre);
    ASSERT_TRUE(hit.hit);
    // The 32^3 phantom spans [-16, 16] mm; its skull surface on the z axis is
    // at 0.9 * 16 = 14.4 mm, smeared over about a voxel by partial volume
    // and trilinear sampling, so the first opaque sample lies within a
    // voxel of it. The pixel centre is half a pixel (0.5 mm there) off axis.
    EXPECT_NEAR(hit.position[0], 0.0, 0.6);
    EXPECT_NEAR(hit.position[1], 0.0, 0.6);
    EXPECT_NEAR(hit.position[2], 14.4, 1.0);
    // The voxel containing the hit: index = position + 16, floored.
    for (int a = 0; a < 3; ++a)
        EXPECT_EQ(hit.voxel[a], static_cast<std::uint32_t>(std::floor(hit.position[a] + 16.0)));
    // The value is that voxel's, as the demo generator makes it.
    const Volume phantom = makeSheppLoganPhantom(32);
    EXPECT_DOUBLE_EQ(hit.value,
                     phantom.valueAt(static_cast<int>(hit.voxel[0]), static_cast<int>(hit.voxel[1]),
                                     static_cast<int>(hit.voxel[2])));
    EXPECT_GT(hit.value, 0.0);

    // The corner pixel's ray passes beside the volume (37 mm off axis).
    auto corner = pickAt(*c, 0, 0);
    ASSERT_TRUE(corner);
    ASSERT_TRUE(std::holds_alternative<p::PickResult>(*corner));
    EXPECT_FALSE(std::get<p::PickResult>(*corner).hit);
}

TEST_F(PickGLTest, OutsideViewportOrWithoutDatasetIsRefused) {
    auto fresh = test::connectTo(*server);
    auto welcome = fresh->handshake();
    ASSERT_TRUE(welcome.ok());
    const auto& features = welcome->capabilities.features;
    EXPECT_NE(std::find(features.begin(), features.end(), "pick"), features.end());
    auto early = pickAt(*fresh, 1, 1);
    ASSERT_TRUE(early && std::holds_alternative<p::ErrorMessage>(*early));
    EXPECT_EQ(std::get<p::ErrorMessage>(*early).code, p::ErrorCode::BadState);

    auto c = test::openSmallPhantom(*server);
    auto wide = pickAt(*c, 64, 0);
    ASSERT_TRUE(wide && std::holds_alternative<p::ErrorMessage>(*wide));
    EXPECT_EQ(std::get<p::ErrorMessage>(*wide).code, p::ErrorCode::OutOfRange);
    EXPECT_EQ(std::get<p::ErrorMessage>(*wide).field, "x");
    auto tall = pickAt(*c, 0, 64);
    ASSERT_TRUE(tall && std::holds_alternative<p::ErrorMessage>(*tall));
    EXPECT_EQ(std::get<p::ErrorMessage>(*tall).field, "y");
}

}  // namespace
}  // namespace obscura
