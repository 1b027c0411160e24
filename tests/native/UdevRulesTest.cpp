// The udev rule shipped in deploy/udev grants access to exactly the devices
// the client recognises: a device added to one list and not the other would
// be found but not opened (or opened but never looked for).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "SpaceMouseReport.h"

namespace obscura::native {
namespace {

std::string hex4(unsigned value) {
    char text[8];
    std::snprintf(text, sizeof text, "%04x", value);
    return text;
}

TEST(UdevRules, ListEveryKnownDeviceAndNoOther) {
    std::ifstream in(std::string(OBSCURA_SOURCE_DIR) + "/deploy/udev/99-obscura-spacemouse.rules");
    ASSERT_TRUE(in) << "deploy/udev/99-obscura-spacemouse.rules missing";
    std::set<std::string> ruled;
    const std::regex rule(
        R"re(ATTR\{idVendor\}=="([0-9a-f]{4})", ATTR\{idProduct\}=="([0-9a-f|]+)")re");
    for (std::string line; std::getline(in, line);) {
        if (line.starts_with("#")) continue;
        std::smatch match;
        if (!std::regex_search(line, match, rule)) continue;
        std::stringstream products(match[2].str());
        for (std::string product; std::getline(products, product, '|');)
            ruled.insert(match[1].str() + ":" + product);
    }
    std::set<std::string> known;
    for (const KnownDevice& device : knownDevices())
        known.insert(hex4(device.vendorId) + ":" + hex4(device.productId));
    EXPECT_EQ(ruled, known);
}

}  // namespace
}  // namespace obscura::native
