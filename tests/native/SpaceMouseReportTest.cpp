// The 3D-mouse HID report parser on report bytes as the devices send them
// (SpaceNavigator 046d:c626 split reports, SpaceMouse Wireless 256f:c62e
// combined reports, button reports of 2-button and many-button devices).
#include <gtest/gtest.h>

#include <vector>

#include "SpaceMouseReport.h"

namespace obscura::native {
namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(SpaceMouseReport, SplitTranslationReport) {
    SixDofState state;
    // Cap pushed right (+300), pulled a little towards the user (+12) and
    // lifted (-350: +z is down).
    const Bytes report{0x01, 0x2c, 0x01, 0x0c, 0x00, 0xa2, 0xfe};
    EXPECT_EQ(applyReport(report, state), ReportKind::Translation);
    EXPECT_EQ(state.translation, (std::array<int, 3>{300, 12, -350}));
    EXPECT_EQ(state.rotation, (std::array<int, 3>{0, 0, 0}));
}

TEST(SpaceMouseReport, SplitRotationReportKeepsTranslation) {
    SixDofState state;
    ASSERT_EQ(applyReport(Bytes{0x01, 0x05, 0x00, 0x00, 0x00, 0x00, 0x00}, state),
              ReportKind::Translation);
    // Captured from a SpaceNavigator: rotation about the second axis, -30.
    EXPECT_EQ(applyReport(Bytes{0x02, 0x00, 0x00, 0xe2, 0xff, 0x00, 0x00}, state),
              ReportKind::Rotation);
    EXPECT_EQ(state.rotation, (std::array<int, 3>{0, -30, 0}));
    EXPECT_EQ(state.translation, (std::array<int, 3>{5, 0, 0}));
}

TEST(SpaceMouseReport, CombinedReportOfNewerDevices) {
    SixDofState state;
    const Bytes report{0x01, 0x10, 0x00, 0xf6, 0xff, 0x5e, 0x01,
                       0x00, 0x00, 0x14, 0x00, 0xec, 0xff};
    EXPECT_EQ(applyReport(report, state), ReportKind::Motion);
    EXPECT_EQ(state.translation, (std::array<int, 3>{16, -10, 350}));
    EXPECT_EQ(state.rotation, (std::array<int, 3>{0, 20, -20}));
}

TEST(SpaceMouseReport, ExtremeValuesAreSigned16Bit) {
    SixDofState state;
    ASSERT_EQ(applyReport(Bytes{0x02, 0xff, 0x7f, 0x00, 0x80, 0xff, 0xff}, state),
              ReportKind::Rotation);
    EXPECT_EQ(state.rotation, (std::array<int, 3>{32767, -32768, -1}));
}

TEST(SpaceMouseReport, ButtonReports) {
    SixDofState state;
    EXPECT_EQ(applyReport(Bytes{0x03, 0x01, 0x00}, state), ReportKind::Buttons);
    EXPECT_EQ(state.buttons, 1u);
    applyReport(Bytes{0x03, 0x03, 0x00}, state);
    EXPECT_EQ(state.buttons, 3u);
    applyReport(Bytes{0x03, 0x00, 0x00}, state);
    EXPECT_EQ(state.buttons, 0u);
    // SpaceMouse Pro: four bytes of bitmask, bit 12 pressed.
    applyReport(Bytes{0x03, 0x00, 0x10, 0x00, 0x00}, state);
    EXPECT_EQ(state.buttons, 1u << 12);
}

TEST(SpaceMouseReport, OtherReportsAreIgnoredAndChangeNothing) {
    SixDofState state;
    applyReport(Bytes{0x01, 0x64, 0x00, 0x00, 0x00, 0x00, 0x00}, state);
    const SixDofState before = state;
    EXPECT_EQ(applyReport(Bytes{}, state), ReportKind::Ignored);
    EXPECT_EQ(applyReport(Bytes{0x04, 0x01}, state), ReportKind::Ignored);        // LED
    EXPECT_EQ(applyReport(Bytes{0x01, 0x00, 0x00}, state), ReportKind::Ignored);  // truncated
    EXPECT_EQ(applyReport(Bytes{0x02, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00, 0x04}, state),
              ReportKind::Ignored);  // too long for a rotation report
    EXPECT_EQ(applyReport(Bytes{0x03}, state), ReportKind::Ignored);
    EXPECT_EQ(state, before);
}

TEST(SpaceMouseReport, KnownDevicesByVendorAndProduct) {
    ASSERT_NE(findKnownDevice(0x046d, 0xc626), nullptr);
    EXPECT_NE(findKnownDevice(0x046d, 0xc626)->name.find("SpaceNavigator"), std::string::npos);
    EXPECT_NE(findKnownDevice(0x256f, 0xc62e), nullptr);
    EXPECT_NE(findKnownDevice(0x256f, 0xc635), nullptr);
    EXPECT_NE(findKnownDevice(0x046d, 0xc603), nullptr);
    // A Logitech mouse and a product id under the wrong vendor are not 3D mice.
    EXPECT_EQ(findKnownDevice(0x046d, 0xc077), nullptr);
    EXPECT_EQ(findKnownDevice(0x256f, 0xc626), nullptr);
    for (const KnownDevice& device : knownDevices())
        EXPECT_TRUE(device.vendorId == VENDOR_LOGITECH || device.vendorId == VENDOR_3DCONNEXION);
}

}  // namespace
}  // namespace obscura::native
