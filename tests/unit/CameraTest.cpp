#include "obscura/render/Camera.h"

#include <cmath>

#include <gtest/gtest.h>

namespace obscura {
namespace {

TEST(Camera, OrbitPlacesEyeAtDistanceTimesRadius) {
    auto c = Camera::parse("orbit:90,0,2", 10.0f);
    ASSERT_TRUE(c) << c.message();
    EXPECT_NEAR(c->eye.x, 20.0f, 1e-4f);
    EXPECT_NEAR(c->eye.y, 0.0f, 1e-4f);
    EXPECT_NEAR(glm::length(c->eye), 20.0f, 1e-4f);
    EXPECT_EQ(c->projection, Projection::Perspective);
}

TEST(Camera, OrbitAtThePoleKeepsAValidBasis) {
    auto c = Camera::parse("orbit:0,90,3,ortho", 1.0f);
    ASSERT_TRUE(c) << c.message();
    EXPECT_EQ(c->projection, Projection::Orthographic);
    EXPECT_TRUE(c->validate());
    EXPECT_NEAR(glm::length(c->right()), 1.0f, 1e-5f);
}

TEST(Camera, LookAtParsesUpAndFov) {
    auto c = Camera::parse("lookat:0,0,5,0,0,0,0,1,0,45", 1.0f);
    ASSERT_TRUE(c) << c.message();
    EXPECT_FLOAT_EQ(c->fovYDegrees, 45.0f);
    EXPECT_NEAR(c->forward().z, -1.0f, 1e-6f);
}

TEST(Camera, RejectsMalformedSpecs) {
    EXPECT_FALSE(Camera::parse("orbit:1,2", 1.0f));
    EXPECT_FALSE(Camera::parse("orbit:1,2,-3", 1.0f));
    EXPECT_FALSE(Camera::parse("orbit:a,b,c", 1.0f));
    EXPECT_FALSE(Camera::parse("orbit:nan,0,2", 1.0f));
    EXPECT_FALSE(Camera::parse("spin:1,2,3", 1.0f));
    EXPECT_FALSE(Camera::parse("lookat:0,0,0,0,0,0", 1.0f));        // eye == target
    EXPECT_FALSE(Camera::parse("lookat:0,5,0,0,0,0,0,1,0", 1.0f));  // up parallel
}

TEST(Camera, ViewMatrixMapsTargetOntoNegativeZ) {
    Camera c;
    c.eye = {0, 0, 10};
    const glm::vec4 t = c.viewMatrix() * glm::vec4(c.target, 1.0f);
    EXPECT_NEAR(t.z, -10.0f, 1e-5f);
}

}  // namespace
}  // namespace obscura
