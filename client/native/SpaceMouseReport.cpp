#include "SpaceMouseReport.h"

namespace obscura::native {
namespace {

constexpr std::uint8_t REPORT_TRANSLATION = 1;
constexpr std::uint8_t REPORT_ROTATION = 2;
constexpr std::uint8_t REPORT_BUTTONS = 3;

int readInt16(std::span<const std::uint8_t> bytes, std::size_t at) {
    const auto raw = static_cast<std::uint16_t>(bytes[at] | (bytes[at + 1] << 8));
    return static_cast<std::int16_t>(raw);
}

std::array<int, 3> readVector(std::span<const std::uint8_t> bytes, std::size_t at) {
    return {readInt16(bytes, at), readInt16(bytes, at + 2), readInt16(bytes, at + 4)};
}

// From the vendors' product lists (3Dconnexion, Linux hid-ids.h, spacenavd).
constexpr KnownDevice KNOWN_DEVICES[] = {
    {VENDOR_LOGITECH, 0xc603, "3Dconnexion SpaceMouse Plus XT"},
    {VENDOR_LOGITECH, 0xc605, "3Dconnexion CADMan"},
    {VENDOR_LOGITECH, 0xc606, "3Dconnexion SpaceMouse Classic"},
    {VENDOR_LOGITECH, 0xc621, "3Dconnexion SpaceBall 5000"},
    {VENDOR_LOGITECH, 0xc623, "3Dconnexion SpaceTraveler"},
    {VENDOR_LOGITECH, 0xc625, "3Dconnexion SpacePilot"},
    {VENDOR_LOGITECH, 0xc626, "3Dconnexion SpaceNavigator"},
    {VENDOR_LOGITECH, 0xc627, "3Dconnexion SpaceExplorer"},
    {VENDOR_LOGITECH, 0xc628, "3Dconnexion SpaceNavigator for Notebooks"},
    {VENDOR_LOGITECH, 0xc629, "3Dconnexion SpacePilot Pro"},
    {VENDOR_LOGITECH, 0xc62b, "3Dconnexion SpaceMouse Pro"},
    {VENDOR_3DCONNEXION, 0xc62e, "3Dconnexion SpaceMouse Wireless (cable)"},
    {VENDOR_3DCONNEXION, 0xc62f, "3Dconnexion SpaceMouse Wireless (receiver)"},
    {VENDOR_3DCONNEXION, 0xc631, "3Dconnexion SpaceMouse Pro Wireless (cable)"},
    {VENDOR_3DCONNEXION, 0xc632, "3Dconnexion SpaceMouse Pro Wireless (receiver)"},
    {VENDOR_3DCONNEXION, 0xc633, "3Dconnexion SpaceMouse Enterprise"},
    {VENDOR_3DCONNEXION, 0xc635, "3Dconnexion SpaceMouse Compact"},
    {VENDOR_3DCONNEXION, 0xc636, "3Dconnexion SpaceMouse Module"},
    {VENDOR_3DCONNEXION, 0xc652, "3Dconnexion Universal Receiver"},
};

}  // namespace

ReportKind applyReport(std::span<const std::uint8_t> report, SixDofState& state) {
    if (report.empty()) return ReportKind::Ignored;
    const std::uint8_t id = report[0];
    if (id == REPORT_TRANSLATION && report.size() == 13) {
        state.translation = readVector(report, 1);
        state.rotation = readVector(report, 7);
        return ReportKind::Motion;
    }
    if (id == REPORT_TRANSLATION && report.size() == 7) {
        state.translation = readVector(report, 1);
        return ReportKind::Translation;
    }
    if (id == REPORT_ROTATION && report.size() == 7) {
        state.rotation = readVector(report, 1);
        return ReportKind::Rotation;
    }
    if (id == REPORT_BUTTONS && report.size() >= 2 && report.size() <= 5) {
        std::uint32_t buttons = 0;
        for (std::size_t i = 1; i < report.size(); ++i)
            buttons |= static_cast<std::uint32_t>(report[i]) << (8 * (i - 1));
        state.buttons = buttons;
        return ReportKind::Buttons;
    }
    return ReportKind::Ignored;
}

std::span<const KnownDevice> knownDevices() {
    return KNOWN_DEVICES;
}

const KnownDevice* findKnownDevice(std::uint16_t vendorId, std::uint16_t productId) {
    for (const KnownDevice& device : KNOWN_DEVICES)
        if (device.vendorId == vendorId && device.productId == productId) return &device;
    return nullptr;
}

}  // namespace obscura::native
