// The native client's orientation cube math (client/native/OrientationCube):
// the face towards the viewer and the edge labels for known cameras, for a
// scanned volume (placed in patient orientation: world = (L, S, -P)) and a
// synthetic one (index axes = patient axes), as dataset_opened sends them.
#include "OrientationCube.h"

#include <cmath>

#include <gtest/gtest.h>

namespace obscura::native {
namespace {

constexpr Mat3d SCANNED = {1, 0, 0, 0, 0, 1, 0, -1, 0};

Orientation seenFrom(double azimuth, double elevation, const Mat3d& patientToWorld) {
    protocol::Orbit orbit;
    orbit.azimuth = azimuth;
    orbit.elevation = elevation;
    return orientationOf(screenFromPatient(orbitBasis(orbit), patientToWorld));
}

using Edges = std::array<std::string, 4>;  // left, right, top, bottom

TEST(OrientationCube, LabelsNameTheStrongestAxesFirst) {
    EXPECT_EQ(directionLabel({1, 0, 0}), "L");
    EXPECT_EQ(directionLabel({0, -0.8, 0.6}), "AS");
    EXPECT_EQ(directionLabel({-0.05, 0, -2}), "I");
    EXPECT_EQ(directionLabel({0.2, -1, 0}), "AL");
    EXPECT_EQ(directionLabel({0, 0, 0}), "");
}

TEST(OrientationCube, ScannedVolumeFromTheFrontTheLeftAndAbove) {
    const Orientation front = seenFrom(0, 0, SCANNED);
    EXPECT_EQ(front.front, 'A');
    EXPECT_EQ(front.edges, (Edges{"R", "L", "S", "I"}));
    const Orientation left = seenFrom(90, 0, SCANNED);
    EXPECT_EQ(left.front, 'L');
    EXPECT_EQ(left.edges, (Edges{"A", "P", "S", "I"}));
    const Orientation above = seenFrom(0, 89, SCANNED);
    EXPECT_EQ(above.front, 'S');
    EXPECT_EQ(above.edges[2], "P");
    EXPECT_EQ(seenFrom(180, 0, SCANNED).front, 'P');
    EXPECT_EQ(seenFrom(30, 20, SCANNED).edges[1], "LP");
}

TEST(OrientationCube, SyntheticVolumeKeepsItsIndexAxes) {
    const Orientation o = seenFrom(0, 0, IDENTITY3);
    EXPECT_EQ(o.front, 'S');
    EXPECT_EQ(o.edges, (Edges{"R", "L", "P", "A"}));
}

TEST(OrientationCube, VisibleFacesAreFrontFacingAndPaintedFarFirst) {
    protocol::Orbit orbit;
    orbit.azimuth = 30;
    orbit.elevation = 20;
    const auto faces = visibleFaces(screenFromPatient(orbitBasis(orbit), SCANNED));
    ASSERT_EQ(faces.size(), 3u);  // a cube seen off every axis shows three faces
    EXPECT_EQ(faces.back().label, 'A');
    for (std::size_t i = 1; i < faces.size(); ++i) EXPECT_LE(faces[i - 1].facing, faces[i].facing);
    // The front face's centre is its normal's projection; its corners are
    // the unit square turned towards the viewer (within sqrt(3)).
    for (const auto& c : faces.back().corners) EXPECT_LE(std::hypot(c[0], c[1]), std::sqrt(3.0));
    const auto straight = visibleFaces(screenFromPatient(orbitBasis({}), SCANNED));
    ASSERT_EQ(straight.size(), 1u);
    EXPECT_EQ(straight[0].label, 'A');
    EXPECT_NEAR(straight[0].facing, 1.0, 1e-12);
}

}  // namespace
}  // namespace obscura::native
