#pragma once
// HID input reports of 3Dconnexion 6-DoF mice (SpaceNavigator, SpaceMouse,
// SpacePilot, ... families), parsed from raw bytes. Pure: no libusb here, so
// the parser is tested on recorded report bytes (tests/native).
//
// Report layouts (first byte is the HID report id, values int16 little-endian,
// raw range about +-350, larger on some firmware):
//   id 1, 7 bytes:  translation x, y, z          (older devices, 0x046d)
//   id 2, 7 bytes:  rotation rx, ry, rz          (older devices, 0x046d)
//   id 1, 13 bytes: translation then rotation    (newer devices, 0x256f)
//   id 3, 2..5 bytes: button bitmask, little-endian, bit i = button i
// Device axes: +x right, +y towards the user, +z down (pressing the cap);
// rx/ry/rz are the rotations about those axes.
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace obscura::native {

// The six device axes in report order, then the buttons.
struct SixDofState {
    std::array<int, 3> translation{0, 0, 0};
    std::array<int, 3> rotation{0, 0, 0};
    std::uint32_t buttons = 0;
    bool operator==(const SixDofState&) const = default;
};

enum class ReportKind { Ignored, Translation, Rotation, Motion, Buttons };

// Applies one input report to the state and says which part it updated.
// Unknown report ids and reports of an unexpected length are Ignored and
// leave the state unchanged (a device may send LED or status reports).
ReportKind applyReport(std::span<const std::uint8_t> report, SixDofState& state);

struct KnownDevice {
    std::uint16_t vendorId;
    std::uint16_t productId;
    std::string_view name;
};

inline constexpr std::uint16_t VENDOR_LOGITECH = 0x046d;     // older 3Dconnexion devices
inline constexpr std::uint16_t VENDOR_3DCONNEXION = 0x256f;  // devices since 2013

// Every 6-DoF device this client recognises by vendor and product id.
std::span<const KnownDevice> knownDevices();
// The entry for a vendor/product pair, or nullptr.
const KnownDevice* findKnownDevice(std::uint16_t vendorId, std::uint16_t productId);

}  // namespace obscura::native
