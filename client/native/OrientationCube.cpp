#include "OrientationCube.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace obscura::native {
namespace {

struct Face {
    Vec3d normal;
    char label;
};

// Outward normals in patient space (LPS): +x left, +y posterior, +z superior.
constexpr Face FACES[] = {{{1, 0, 0}, 'L'}, {{-1, 0, 0}, 'R'}, {{0, -1, 0}, 'A'},
                          {{0, 1, 0}, 'P'}, {{0, 0, 1}, 'S'},  {{0, 0, -1}, 'I'}};

Vec3d rotate(const Mat3d& m, const Vec3d& v) {
    Vec3d out{};
    for (std::size_t r = 0; r < 3; ++r)
        out[r] = m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2];
    return out;
}

Vec3d row(const Mat3d& m, std::size_t r, double sign) {
    return {sign * m[3 * r], sign * m[3 * r + 1], sign * m[3 * r + 2]};
}

}  // namespace

CameraBasis orbitBasis(const protocol::Orbit& orbit) {
    const double az = orbit.azimuth * std::numbers::pi / 180.0;
    const double el = orbit.elevation * std::numbers::pi / 180.0;
    CameraBasis b;
    b.back = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
    b.right = {std::cos(az), 0.0, -std::sin(az)};
    // up = back x right
    b.up = {b.back[1] * b.right[2] - b.back[2] * b.right[1],
            b.back[2] * b.right[0] - b.back[0] * b.right[2],
            b.back[0] * b.right[1] - b.back[1] * b.right[0]};
    return b;
}

Mat3d screenFromPatient(const CameraBasis& camera, const Mat3d& patientToWorld) {
    const Vec3d* rows[] = {&camera.right, &camera.up, &camera.back};
    Mat3d m{};
    for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t c = 0; c < 3; ++c)
            m[3 * r + c] = (*rows[r])[0] * patientToWorld[c] +
                           (*rows[r])[1] * patientToWorld[3 + c] +
                           (*rows[r])[2] * patientToWorld[6 + c];
    return m;
}

std::string directionLabel(const Vec3d& d) {
    const double length = std::hypot(d[0], d[1], d[2]);
    if (!(length > 0.0)) return "";
    constexpr char LETTERS[3][2] = {{'L', 'R'}, {'P', 'A'}, {'S', 'I'}};
    std::array<std::size_t, 3> order{0, 1, 2};
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return std::abs(d[a]) > std::abs(d[b]); });
    std::string label;
    for (const std::size_t i : order)
        if (std::abs(d[i]) / length >= 0.1) label += LETTERS[i][d[i] > 0.0 ? 0 : 1];
    return label;
}

Orientation orientationOf(const Mat3d& m) {
    Orientation o;
    double best = -2.0;
    for (const Face& f : FACES) {
        const double z = rotate(m, f.normal)[2];
        if (z > best) {
            best = z;
            o.front = f.label;
        }
    }
    o.edges = {directionLabel(row(m, 0, -1.0)), directionLabel(row(m, 0, 1.0)),
               directionLabel(row(m, 1, 1.0)), directionLabel(row(m, 1, -1.0))};
    return o;
}

std::vector<CubeFace> visibleFaces(const Mat3d& m) {
    std::vector<CubeFace> faces;
    for (const Face& f : FACES) {
        const Vec3d n = rotate(m, f.normal);
        if (n[2] <= 1e-3) continue;
        std::size_t axis = 0;
        while (f.normal[axis] == 0.0) ++axis;
        const std::size_t u = axis == 0 ? 1 : 0;
        const std::size_t v = axis == 2 ? 1 : 2;
        CubeFace face;
        face.label = f.label;
        face.facing = n[2];
        face.centre = {n[0], n[1]};
        constexpr double SQUARE[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (std::size_t i = 0; i < 4; ++i) {
            Vec3d corner = f.normal;
            corner[u] = SQUARE[i][0];
            corner[v] = SQUARE[i][1];
            const Vec3d s = rotate(m, corner);
            face.corners[i] = {s[0], s[1]};
        }
        faces.push_back(face);
    }
    std::sort(faces.begin(), faces.end(),
              [](const CubeFace& a, const CubeFace& b) { return a.facing < b.facing; });
    return faces;
}

}  // namespace obscura::native
