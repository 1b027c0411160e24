#pragma once
// Pinhole or orthographic camera in world space: millimetres, the volume
// centred at the origin with its index axes along x, y, z.
#include <string_view>

#include <glm/glm.hpp>

#include "obscura/util/Result.h"

namespace obscura {

enum class Projection { Perspective, Orthographic };

struct Camera {
    glm::vec3 eye{0.0f, 0.0f, 3.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDegrees = 30.0f;  // perspective
    float orthoHeight = 2.0f;   // orthographic: world height of the view
    Projection projection = Projection::Perspective;

    // "orbit:AZ,EL,DIST[,ortho]": azimuth about +y and elevation in degrees,
    // distance in units of the volume's bounding radius, looking at the centre.
    // "lookat:EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ[,FOV]]" in world millimetres.
    static Result<Camera> parse(std::string_view spec, float boundingRadius);
    static Camera orbit(float azimuthDeg, float elevationDeg, float distance, float boundingRadius);

    // Finite, eye != target, up not parallel to the view direction, sane fov.
    Status validate() const;

    glm::vec3 forward() const;
    glm::vec3 right() const;  // orthonormal camera basis
    glm::vec3 trueUp() const;
    glm::mat4 viewMatrix() const;
    glm::mat4 projectionMatrix(float aspect, float nearPlane, float farPlane) const;
};

}  // namespace obscura
