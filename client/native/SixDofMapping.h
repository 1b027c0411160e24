#pragma once
// Turns a 6-DoF device state (SpaceMouseReport.h) into camera motion: dead
// zone, sensitivity, and which device axis drives which camera channel with
// which sign. The device reports a deflection, so motion is a rate: the
// result scales with the frame time. Pure, unit-tested in tests/native.
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "CameraMotion.h"
#include "SpaceMouseReport.h"

namespace obscura::native {

// Device axes in SixDofState order.
enum class DeviceAxis { Tx, Ty, Tz, Rx, Ry, Rz, None };
// Camera channels in CameraMotion order.
enum class CameraChannel { Azimuth, Elevation, PanRight, PanUp, ZoomIn };
inline constexpr std::size_t CAMERA_CHANNELS = 5;

struct AxisBinding {
    DeviceAxis axis = DeviceAxis::None;
    bool inverted = false;
};

struct SixDofSettings {
    // Raw deflections with a magnitude at or below this are zero (the cap
    // never rests exactly at 0).
    int deadZone = 16;
    // Raw deflection that counts as full (350 on every known device).
    double fullScale = 350.0;
    // Multiplies every rate.
    double sensitivity = 1.0;
    // Rates at full deflection and sensitivity 1.
    double orbitDegreesPerSecond = 120.0;
    double panDistancesPerSecond = 0.6;
    double zoomPerSecond = 1.2;  // natural log of the distance factor
    // Defaults: twist the cap to turn, tilt it forward to look from above,
    // slide it to pan, push it away to zoom in.
    std::array<AxisBinding, CAMERA_CHANNELS> bindings{{
        {DeviceAxis::Rz, true},   // Azimuth
        {DeviceAxis::Rx, false},  // Elevation
        {DeviceAxis::Tx, false},  // PanRight
        {DeviceAxis::Tz, true},   // PanUp: lifting the cap pans up (+z is down)
        {DeviceAxis::Ty, true},   // ZoomIn: pushing away (-y) zooms in
    }};
};

// A deflection in [-1, 1] after the dead zone; continuous at the dead zone's
// edge (the output starts from 0 there rather than jumping).
double shapeDeflection(int raw, int deadZone, double fullScale);

CameraMotion mapSixDof(const SixDofState& state, const SixDofSettings& settings, double dtSeconds);

// "tx".."rz" or "none".
std::optional<DeviceAxis> deviceAxisFromName(std::string_view name);
// Parses a mapping like "azimuth=-rz,elevation=rx,pan_right=tx,pan_up=-tz,zoom=-ty";
// channels not named keep their binding. Returns an error text on bad input.
std::optional<std::string> parseBindings(std::string_view text, SixDofSettings& settings);

}  // namespace obscura::native
