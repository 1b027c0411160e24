#pragma once
// The 3D view's orientation cube and edge labels (docs/native-client.md):
// from the orbit camera and dataset_opened.patient_to_world, where each
// patient direction (LPS) appears on screen. Pure math, no ImGui, so it is
// unit-tested; OrientationOverlay draws it.
#include <array>
#include <string>
#include <vector>

#include "obscura/protocol/ClientMessages.h"

namespace obscura::native {

using Vec3d = std::array<double, 3>;
using Mat3d = std::array<double, 9>;  // row-major

inline constexpr Mat3d IDENTITY3 = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// The camera's image axes in world space, as the server builds them from
// an orbit (azimuth about world +y, elevation towards it).
struct CameraBasis {
    Vec3d right;
    Vec3d up;
    Vec3d back;  // from the target towards the eye
};
CameraBasis orbitBasis(const protocol::Orbit& orbit);

// Rows: the patient directions of the screen's right, up and towards-the-
// viewer axes; screen = rows (right, up, back) x patientToWorld x patient.
Mat3d screenFromPatient(const CameraBasis& camera, const Mat3d& patientToWorld);

// Letters of the patient axes a direction points along, strongest first,
// each axis with at least 0.1 of the unit vector (as the slice views'
// labels): (0, -0.8, 0.6) is "AS".
std::string directionLabel(const Vec3d& direction);

struct Orientation {
    char front = '?';                  // the face towards the viewer
    std::array<std::string, 4> edges;  // left, right, top, bottom
};
Orientation orientationOf(const Mat3d& screenFromPatient);

// A face of the cube (half size 1) seen from the viewer: its label, its
// corners on screen (x right, y up) and how squarely it faces the viewer
// (the z of its normal, in (0, 1]). Back faces are left out.
struct CubeFace {
    char label = '?';
    std::array<std::array<double, 2>, 4> corners{};
    std::array<double, 2> centre{};
    double facing = 0.0;
};
// Visible faces, far ones first (the order to paint them in).
std::vector<CubeFace> visibleFaces(const Mat3d& screenFromPatient);

}  // namespace obscura::native
