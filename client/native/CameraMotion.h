#pragma once
// A change of the orbit camera requested by an input device, in the
// camera's own terms; OrbitCamera::apply() turns it into a new pose.

namespace obscura::native {

struct CameraMotion {
    double azimuthDegrees = 0.0;    // about the vertical axis through the target
    double elevationDegrees = 0.0;  // towards looking from above
    double panRight = 0.0;          // target shift, in units of the orbit distance
    double panUp = 0.0;
    double zoomIn = 0.0;  // natural log of the distance reduction factor
    bool any() const {
        return azimuthDegrees != 0.0 || elevationDegrees != 0.0 || panRight != 0.0 ||
               panUp != 0.0 || zoomIn != 0.0;
    }
};

}  // namespace obscura::native
