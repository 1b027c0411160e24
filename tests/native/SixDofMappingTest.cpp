// Dead zone, sensitivity and axis mapping of 6-DoF input to camera motion,
// and the orbit camera that motion moves.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "OrbitCamera.h"
#include "SixDofMapping.h"

namespace obscura::native {
namespace {

SixDofState deflected(DeviceAxis axis, int value) {
    SixDofState state;
    const auto i = static_cast<std::size_t>(axis);
    if (i < 3)
        state.translation[i] = value;
    else
        state.rotation[i - 3] = value;
    return state;
}

TEST(SixDofMapping, DeadZoneSwallowsRestingNoise) {
    SixDofSettings settings;
    settings.deadZone = 16;
    SixDofState state;
    state.translation = {16, -16, 10};
    state.rotation = {-5, 16, 3};
    EXPECT_FALSE(mapSixDof(state, settings, 0.016).any());
    EXPECT_GT(std::abs(mapSixDof(deflected(DeviceAxis::Tx, 17), settings, 1.0).panRight), 0.0);
}

TEST(SixDofMapping, DeflectionIsContinuousAtTheDeadZoneAndClamped) {
    EXPECT_EQ(shapeDeflection(20, 20, 350.0), 0.0);
    EXPECT_NEAR(shapeDeflection(21, 20, 350.0), 1.0 / 330.0, 1e-12);
    EXPECT_DOUBLE_EQ(shapeDeflection(350, 20, 350.0), 1.0);
    EXPECT_DOUBLE_EQ(shapeDeflection(-350, 20, 350.0), -1.0);
    EXPECT_DOUBLE_EQ(shapeDeflection(2000, 20, 350.0), 1.0);  // firmware beyond 350
    EXPECT_NEAR(shapeDeflection(-185, 20, 350.0), -0.5, 1e-12);
}

TEST(SixDofMapping, DefaultMappingAtFullDeflection) {
    SixDofSettings settings;
    // Twisting the cap clockwise seen from above (+rz) turns the view left.
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Rz, 350), settings, 1.0).azimuthDegrees,
                     -settings.orbitDegreesPerSecond);
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Rx, 350), settings, 1.0).elevationDegrees,
                     settings.orbitDegreesPerSecond);
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Tx, 350), settings, 1.0).panRight,
                     settings.panDistancesPerSecond);
    // Lifting the cap (-z) pans up; pushing it away (-y) zooms in.
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Tz, -350), settings, 1.0).panUp,
                     settings.panDistancesPerSecond);
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Ty, -350), settings, 1.0).zoomIn,
                     settings.zoomPerSecond);
    // Roll (ry) drives nothing by default.
    EXPECT_FALSE(mapSixDof(deflected(DeviceAxis::Ry, 350), settings, 1.0).any());
}

TEST(SixDofMapping, RateScalesWithSensitivityAndFrameTime) {
    SixDofSettings settings;
    const SixDofState state = deflected(DeviceAxis::Tx, 183);  // half way past the dead zone
    const double base = mapSixDof(state, settings, 0.02).panRight;
    settings.sensitivity = 3.0;
    EXPECT_NEAR(mapSixDof(state, settings, 0.02).panRight, 3.0 * base, 1e-12);
    EXPECT_NEAR(mapSixDof(state, settings, 0.04).panRight, 6.0 * base, 1e-12);
    EXPECT_NEAR(base, 0.5 * settings.panDistancesPerSecond * 0.02, 1e-12);
}

TEST(SixDofMapping, ParsedBindingsRemapAndInvert) {
    SixDofSettings settings;
    ASSERT_FALSE(parseBindings("azimuth=ry, zoom=tz,pan_up=none", settings).has_value());
    const CameraMotion roll = mapSixDof(deflected(DeviceAxis::Ry, 350), settings, 1.0);
    EXPECT_DOUBLE_EQ(roll.azimuthDegrees, settings.orbitDegreesPerSecond);
    // Pushing the cap down (+z) now zooms in, and no longer pans.
    const CameraMotion push = mapSixDof(deflected(DeviceAxis::Tz, 350), settings, 1.0);
    EXPECT_DOUBLE_EQ(push.zoomIn, settings.zoomPerSecond);
    EXPECT_EQ(push.panUp, 0.0);
    ASSERT_FALSE(parseBindings("zoom=-tz", settings).has_value());
    EXPECT_DOUBLE_EQ(mapSixDof(deflected(DeviceAxis::Tz, 350), settings, 1.0).zoomIn,
                     -settings.zoomPerSecond);
}

TEST(SixDofMapping, BadBindingsAreRefusedWithTheReason) {
    SixDofSettings settings;
    const auto before = settings.bindings[0].axis;
    auto error = parseBindings("spin=rz", settings);
    ASSERT_TRUE(error.has_value());
    EXPECT_NE(error->find("spin"), std::string::npos);
    error = parseBindings("azimuth=rw", settings);
    ASSERT_TRUE(error.has_value());
    EXPECT_NE(error->find("rw"), std::string::npos);
    EXPECT_TRUE(parseBindings("azimuth", settings).has_value());
    EXPECT_EQ(settings.bindings[0].axis, before);
}

TEST(OrbitCamera, HomeMatchesTheServersDefaultView) {
    protocol::DatasetInfo dataset;
    dataset.dims = {32, 32, 32};
    dataset.spacing = {1.0, 1.0, 2.0};
    const OrbitCamera camera = OrbitCamera::home(dataset);
    const double radius = 0.5 * std::sqrt(32.0 * 32 + 32.0 * 32 + 64.0 * 64);
    EXPECT_DOUBLE_EQ(camera.orbit().distance, 2.6 * radius);
    EXPECT_EQ(camera.orbit().azimuth, 30.0);
    EXPECT_EQ(camera.orbit().elevation, 20.0);
}

TEST(OrbitCamera, AnglesWrapAndClampAndResetRestoresHome) {
    OrbitCamera camera;
    camera.setOrbit({170.0, 80.0, 10.0, {0.0, 0.0, 0.0}});
    camera.setHome();
    CameraMotion motion;
    motion.azimuthDegrees = 20.0;
    motion.elevationDegrees = 30.0;
    camera.apply(motion);
    EXPECT_NEAR(camera.orbit().azimuth, -170.0, 1e-9);
    EXPECT_EQ(camera.orbit().elevation, 88.0);  // short of the pole
    camera.reset();
    EXPECT_EQ(camera.orbit().azimuth, 170.0);
    EXPECT_EQ(camera.orbit().elevation, 80.0);
}

TEST(OrbitCamera, ZoomIsExponentialAndPanStaysInTheViewPlane) {
    OrbitCamera camera;
    camera.setOrbit({30.0, 20.0, 10.0, {0.0, 0.0, 0.0}});
    CameraMotion zoom;
    zoom.zoomIn = std::log(2.0);
    camera.apply(zoom);
    EXPECT_NEAR(camera.orbit().distance, 5.0, 1e-9);

    CameraMotion pan;
    pan.panRight = 0.1;
    pan.panUp = 0.2;
    camera.apply(pan);
    const auto& t = camera.orbit().target;
    const double az = 30.0 * std::numbers::pi / 180.0;
    const double el = 20.0 * std::numbers::pi / 180.0;
    const double towardsEye[3] = {std::cos(el) * std::sin(az), std::sin(el),
                                  std::cos(el) * std::cos(az)};
    EXPECT_NEAR(t[0] * towardsEye[0] + t[1] * towardsEye[1] + t[2] * towardsEye[2], 0.0, 1e-9);
    // 0.1 and 0.2 orbit distances (5) along orthonormal axes.
    EXPECT_NEAR(std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]), 5.0 * std::sqrt(0.01 + 0.04),
                1e-9);
    EXPECT_GT(t[1], 0.0);  // up has a positive world-y part at elevation 20
}

TEST(OrbitCamera, MessageCarriesPoseAndProjection) {
    OrbitCamera camera;
    camera.setOrbit({-45.0, 10.0, 7.0, {1.0, 2.0, 3.0}});
    camera.projection = protocol::Projection::Orthographic;
    const protocol::SetCamera message = camera.toMessage();
    const auto& orbit = std::get<protocol::Orbit>(message.pose);
    EXPECT_EQ(orbit.azimuth, -45.0);
    EXPECT_EQ(orbit.distance, 7.0);
    EXPECT_EQ(orbit.target, (protocol::Vec3{1.0, 2.0, 3.0}));
    EXPECT_EQ(message.projection, protocol::Projection::Orthographic);
}

}  // namespace
}  // namespace obscura::native
