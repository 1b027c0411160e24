#include "SixDofMapping.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace obscura::native {
namespace {

int axisValue(const SixDofState& state, DeviceAxis axis) {
    switch (axis) {
        case DeviceAxis::Tx:
        case DeviceAxis::Ty:
        case DeviceAxis::Tz:
            return state.translation[static_cast<std::size_t>(axis)];
        case DeviceAxis::Rx:
        case DeviceAxis::Ry:
        case DeviceAxis::Rz:
            return state.rotation[static_cast<std::size_t>(axis) - 3];
        case DeviceAxis::None:
            break;
    }
    return 0;
}

constexpr std::string_view AXIS_NAMES[] = {"tx", "ty", "tz", "rx", "ry", "rz", "none"};
constexpr std::string_view CHANNEL_NAMES[] = {"azimuth", "elevation", "pan_right", "pan_up",
                                              "zoom"};

std::string_view trim(std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
}

}  // namespace

double shapeDeflection(int raw, int deadZone, double fullScale) {
    const int magnitude = std::abs(raw);
    if (magnitude <= deadZone || fullScale <= deadZone) return 0.0;
    const double shaped = std::min(1.0, (magnitude - deadZone) / (fullScale - deadZone));
    return raw < 0 ? -shaped : shaped;
}

CameraMotion mapSixDof(const SixDofState& state, const SixDofSettings& settings, double dtSeconds) {
    std::array<double, CAMERA_CHANNELS> channel{};
    for (std::size_t i = 0; i < CAMERA_CHANNELS; ++i) {
        const AxisBinding& binding = settings.bindings[i];
        const double deflection =
            shapeDeflection(axisValue(state, binding.axis), settings.deadZone, settings.fullScale);
        channel[i] =
            (binding.inverted ? -deflection : deflection) * settings.sensitivity * dtSeconds;
    }
    CameraMotion motion;
    motion.azimuthDegrees = channel[0] * settings.orbitDegreesPerSecond;
    motion.elevationDegrees = channel[1] * settings.orbitDegreesPerSecond;
    motion.panRight = channel[2] * settings.panDistancesPerSecond;
    motion.panUp = channel[3] * settings.panDistancesPerSecond;
    motion.zoomIn = channel[4] * settings.zoomPerSecond;
    return motion;
}

std::optional<DeviceAxis> deviceAxisFromName(std::string_view name) {
    for (std::size_t i = 0; i < std::size(AXIS_NAMES); ++i)
        if (AXIS_NAMES[i] == name) return static_cast<DeviceAxis>(i);
    return std::nullopt;
}

std::optional<std::string> parseBindings(std::string_view text, SixDofSettings& settings) {
    while (!text.empty()) {
        const std::size_t comma = text.find(',');
        const std::string_view item = trim(text.substr(0, comma));
        text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
        if (item.empty()) continue;
        const std::size_t eq = item.find('=');
        if (eq == std::string_view::npos) return "binding '" + std::string(item) + "' has no '='";
        const std::string_view channelName = trim(item.substr(0, eq));
        std::string_view axisName = trim(item.substr(eq + 1));
        const bool inverted = axisName.starts_with('-');
        if (inverted) axisName.remove_prefix(1);
        const auto channel =
            std::find(std::begin(CHANNEL_NAMES), std::end(CHANNEL_NAMES), channelName);
        if (channel == std::end(CHANNEL_NAMES))
            return "unknown camera channel '" + std::string(channelName) +
                   "' (azimuth, elevation, pan_right, pan_up, zoom)";
        const auto axis = deviceAxisFromName(axisName);
        if (!axis)
            return "unknown device axis '" + std::string(axisName) +
                   "' (tx, ty, tz, rx, ry, rz, none)";
        settings.bindings[static_cast<std::size_t>(channel - std::begin(CHANNEL_NAMES))] = {
            *axis, inverted};
    }
    return std::nullopt;
}

}  // namespace obscura::native
