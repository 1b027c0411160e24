#pragma once
// The client's camera: an orbit around a target, the form set_camera sends
// (PROTOCOL.md 4.1). Mouse, keyboard and 6-DoF input all change it through
// CameraMotion, so every device moves the view the same way.
#include "CameraMotion.h"
#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/Types.h"

namespace obscura::native {

class OrbitCamera {
  public:
    // The home pose for a dataset: the server's own default view on
    // open_dataset (azimuth 30, elevation 20, 2.6 bounding radii away).
    static OrbitCamera home(const protocol::DatasetInfo& dataset);

    void apply(const CameraMotion& motion);
    void setHome() { mHome = mOrbit; }
    void reset() { mOrbit = mHome; }
    void setOrbit(const protocol::Orbit& orbit);
    const protocol::Orbit& orbit() const { return mOrbit; }

    double fov = 45.0;
    protocol::Projection projection = protocol::Projection::Perspective;

    protocol::SetCamera toMessage() const;

  private:
    protocol::Orbit mOrbit{30.0, 20.0, 3.0, {0.0, 0.0, 0.0}};
    protocol::Orbit mHome = mOrbit;
};

// Half the diagonal of the dataset's box in world units (mm): dims * spacing.
double boundingRadius(const protocol::DatasetInfo& dataset);

}  // namespace obscura::native
