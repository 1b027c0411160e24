#include "obscura/session/ProtocolMapping.h"

#include <cmath>
#include <vector>

namespace obscura {

namespace {

glm::vec3 toVec(const protocol::Vec3& v) {
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

}  // namespace

Camera cameraFrom(const protocol::SetCamera& m) {
    Camera camera;
    if (const auto* look = std::get_if<protocol::LookAt>(&m.pose)) {
        camera.eye = toVec(look->eye);
        camera.target = toVec(look->target);
        camera.up = toVec(look->up);
    } else {
        const auto& orbit = std::get<protocol::Orbit>(m.pose);
        const double az = orbit.azimuth * M_PI / 180.0;
        const double el = orbit.elevation * M_PI / 180.0;
        const glm::vec3 target = toVec(orbit.target);
        const glm::vec3 dir{static_cast<float>(std::cos(el) * std::sin(az)),
                            static_cast<float>(std::sin(el)),
                            static_cast<float>(std::cos(el) * std::cos(az))};
        camera.target = target;
        camera.eye = target + dir * static_cast<float>(orbit.distance);
        // Straight above or below: pick an up that is not parallel.
        camera.up = std::abs(orbit.elevation) > 89.0 ? glm::vec3(0.0f, 0.0f, -1.0f)
                                                     : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    camera.fovYDegrees = static_cast<float>(m.fov);
    if (m.projection == protocol::Projection::Orthographic) {
        camera.projection = Projection::Orthographic;
        const float distance = glm::length(camera.eye - camera.target);
        camera.orthoHeight = 2.0f * distance * static_cast<float>(std::tan(m.fov * M_PI / 360.0));
    }
    return camera;
}

Light lightFrom(const protocol::SetLight& in, const Camera& camera) {
    Light light;
    light.color = toVec(in.color);
    light.intensity = static_cast<float>(in.intensity);
    const bool cameraSpace = in.space == protocol::LightSpace::Camera;
    auto toWorld = [&](glm::vec3 v) {
        return camera.right() * v.x + camera.trueUp() * v.y - camera.forward() * v.z;
    };
    if (in.kind == protocol::LightKind::Directional) {
        const glm::vec3 d = toVec(in.direction);
        if (cameraSpace && d == glm::vec3(0.0f, 0.0f, -1.0f)) {
            light.type = LightType::Headlight;
        } else {
            light.type = LightType::Directional;
            light.direction = glm::normalize(cameraSpace ? toWorld(d) : d);
        }
    } else {
        light.type = LightType::Point;
        const glm::vec3 p = toVec(in.position);
        light.position = cameraSpace ? camera.eye + toWorld(p) : p;
    }
    return light;
}

Result<TransferFunction> transferFunctionFrom(const protocol::SetTransferFunction& m,
                                              ValueRange range) {
    const bool data = m.domain == protocol::TfDomain::Data;
    const double span = range.max - range.min;
    std::vector<TfPoint> points;
    points.reserve(m.points.size());
    for (const auto& p : m.points) {
        TfPoint point;
        point.value = data ? (span > 0.0 ? (p.value - range.min) / span : 0.0) : p.value;
        for (int i = 0; i < 4; ++i) {
            const double c = p.rgba[static_cast<std::size_t>(i)];
            if (!std::isfinite(c) || c < 0.0 || c > 1.0)
                return makeError("colour and opacity must be in [0,1]");
            point.rgba[i] = static_cast<float>(c);
        }
        points.push_back(point);
    }
    return TransferFunction::fromPoints(std::move(points), "client");
}

}  // namespace obscura
