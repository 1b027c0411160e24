#include "OrbitCamera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace obscura::native {
namespace {

// Short of the poles: the server switches its up vector at 89 degrees.
constexpr double MAX_ELEVATION = 88.0;
constexpr double MIN_DISTANCE = 1e-3;
constexpr double MAX_DISTANCE = 1e6;

double radians(double degrees) {
    return degrees * std::numbers::pi / 180.0;
}

double wrapAzimuth(double degrees) {
    double wrapped = std::fmod(degrees + 180.0, 360.0);
    if (wrapped < 0.0) wrapped += 360.0;
    return wrapped - 180.0;
}

protocol::Vec3 cross(const protocol::Vec3& a, const protocol::Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

protocol::Vec3 normalized(const protocol::Vec3& v) {
    const double length = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (length == 0.0) return {0.0, 0.0, 0.0};
    return {v[0] / length, v[1] / length, v[2] / length};
}

}  // namespace

double boundingRadius(const protocol::DatasetInfo& dataset) {
    double squared = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double extent = dataset.dims[static_cast<std::size_t>(i)] *
                              dataset.spacing[static_cast<std::size_t>(i)];
        squared += extent * extent;
    }
    return std::max(0.5 * std::sqrt(squared), MIN_DISTANCE);
}

OrbitCamera OrbitCamera::home(const protocol::DatasetInfo& dataset) {
    OrbitCamera camera;
    camera.mOrbit = {30.0, 20.0, 2.6 * boundingRadius(dataset), {0.0, 0.0, 0.0}};
    camera.mHome = camera.mOrbit;
    return camera;
}

void OrbitCamera::setOrbit(const protocol::Orbit& orbit) {
    mOrbit = orbit;
    mOrbit.azimuth = wrapAzimuth(orbit.azimuth);
    mOrbit.elevation = std::clamp(orbit.elevation, -MAX_ELEVATION, MAX_ELEVATION);
    mOrbit.distance = std::clamp(orbit.distance, MIN_DISTANCE, MAX_DISTANCE);
}

void OrbitCamera::apply(const CameraMotion& motion) {
    // Pan in the view plane before the angles change, so a combined motion
    // pans along what the user currently sees.
    const double az = radians(mOrbit.azimuth);
    const double el = radians(mOrbit.elevation);
    const protocol::Vec3 towardsEye{std::cos(el) * std::sin(az), std::sin(el),
                                    std::cos(el) * std::cos(az)};
    const protocol::Vec3 viewDirection{-towardsEye[0], -towardsEye[1], -towardsEye[2]};
    const protocol::Vec3 right = normalized(cross(viewDirection, {0.0, 1.0, 0.0}));
    const protocol::Vec3 up = cross(right, viewDirection);
    for (std::size_t i = 0; i < 3; ++i)
        mOrbit.target[i] += (right[i] * motion.panRight + up[i] * motion.panUp) * mOrbit.distance;

    protocol::Orbit next = mOrbit;
    next.azimuth += motion.azimuthDegrees;
    next.elevation += motion.elevationDegrees;
    next.distance *= std::exp(-motion.zoomIn);
    setOrbit(next);
}

protocol::SetCamera OrbitCamera::toMessage() const {
    protocol::SetCamera message;
    message.pose = mOrbit;
    message.projection = projection;
    message.fov = fov;
    return message;
}

}  // namespace obscura::native
