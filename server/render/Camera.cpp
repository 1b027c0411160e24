#include "obscura/render/Camera.h"

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

namespace obscura {
namespace {

Result<std::vector<float>> parseNumbers(std::string_view text, std::string_view spec, bool* ortho) {
    std::vector<float> numbers;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t end = text.find(',', start);
        if (end == std::string_view::npos) end = text.size();
        std::string_view token = text.substr(start, end - start);
        if (token == "ortho" && ortho != nullptr) {
            *ortho = true;
        } else {
            float value = 0.0f;
            const std::string copy(token);
            char* parsedEnd = nullptr;
            value = std::strtof(copy.c_str(), &parsedEnd);
            if (copy.empty() || parsedEnd != copy.c_str() + copy.size() || !std::isfinite(value))
                return makeError("Camera::parse(): '" + copy + "' in '" + std::string(spec) +
                                 "' is not a finite number");
            numbers.push_back(value);
        }
        start = end + 1;
    }
    return numbers;
}

}  // namespace

Camera Camera::orbit(float azimuthDeg, float elevationDeg, float distance, float boundingRadius) {
    const float az = glm::radians(azimuthDeg);
    const float el = glm::radians(elevationDeg);
    Camera camera;
    const glm::vec3 direction(std::cos(el) * std::sin(az), std::sin(el),
                              std::cos(el) * std::cos(az));
    camera.eye = direction * distance * boundingRadius;
    camera.target = glm::vec3(0.0f);
    // Near the poles +y is parallel to the view: use the azimuth's horizontal
    // direction so the image keeps turning smoothly.
    camera.up = std::abs(std::cos(el)) < 1e-3f ? glm::vec3(-std::sin(az), 0.0f, -std::cos(az))
                                               : glm::vec3(0.0f, 1.0f, 0.0f);
    if (elevationDeg < 0.0f && std::abs(std::cos(el)) < 1e-3f) camera.up = -camera.up;
    camera.orthoHeight = 2.2f * boundingRadius;
    return camera;
}

Result<Camera> Camera::parse(std::string_view spec, float boundingRadius) {
    const auto colon = spec.find(':');
    if (colon == std::string_view::npos)
        return makeError("Camera::parse(): '" + std::string(spec) +
                         "' must be orbit:AZ,EL,DIST or lookat:EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ[,FOV]]");
    const std::string_view kind = spec.substr(0, colon);
    bool ortho = false;
    auto numbers = parseNumbers(spec.substr(colon + 1), spec, &ortho);
    if (!numbers) return numbers.error();
    const std::vector<float>& n = *numbers;
    Camera camera;
    if (kind == "orbit") {
        if (n.size() != 3)
            return makeError("Camera::parse(): orbit takes AZ,EL,DIST, got " +
                             std::to_string(n.size()) + " numbers");
        if (n[2] <= 0.0f) return makeError("Camera::parse(): orbit distance must be positive");
        camera = orbit(n[0], n[1], n[2], boundingRadius);
    } else if (kind == "lookat") {
        if (n.size() != 6 && n.size() != 9 && n.size() != 10)
            return makeError("Camera::parse(): lookat takes 6, 9 or 10 numbers, got " +
                             std::to_string(n.size()));
        camera.eye = {n[0], n[1], n[2]};
        camera.target = {n[3], n[4], n[5]};
        if (n.size() >= 9) camera.up = {n[6], n[7], n[8]};
        if (n.size() == 10) camera.fovYDegrees = n[9];
        camera.orthoHeight = 2.2f * boundingRadius;
    } else {
        return makeError("Camera::parse(): unknown camera kind '" + std::string(kind) +
                         "' (orbit, lookat)");
    }
    if (ortho) camera.projection = Projection::Orthographic;
    if (Status s = camera.validate(); !s) return s.error();
    return camera;
}

Status Camera::validate() const {
    auto finite = [](const glm::vec3& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    if (!finite(eye) || !finite(target) || !finite(up))
        return makeError("Camera: eye, target and up must be finite");
    if (glm::length(target - eye) < 1e-6f) return makeError("Camera: eye equals target");
    if (glm::length(glm::cross(glm::normalize(target - eye), up)) < 1e-6f)
        return makeError("Camera: up is parallel to the view direction or zero");
    if (!(fovYDegrees > 0.1f && fovYDegrees < 170.0f))
        return makeError("Camera: fovYDegrees must be in (0.1, 170)");
    if (!(orthoHeight > 0.0f) || !std::isfinite(orthoHeight))
        return makeError("Camera: orthoHeight must be positive");
    return {};
}

glm::vec3 Camera::forward() const {
    return glm::normalize(target - eye);
}
glm::vec3 Camera::right() const {
    return glm::normalize(glm::cross(forward(), up));
}
glm::vec3 Camera::trueUp() const {
    return glm::cross(right(), forward());
}

glm::mat4 Camera::viewMatrix() const {
    return glm::lookAt(eye, target, up);
}

glm::mat4 Camera::projectionMatrix(float aspect, float nearPlane, float farPlane) const {
    if (projection == Projection::Orthographic) {
        const float h = orthoHeight * 0.5f;
        return glm::ortho(-h * aspect, h * aspect, -h, h, nearPlane, farPlane);
    }
    return glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
}

}  // namespace obscura
