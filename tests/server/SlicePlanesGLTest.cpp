// Slice planes in the 3D view against a real obscura-server (set_overlays,
// PROTOCOL.md 4.1, docs/mpr.md section 10): off by default (frames exactly
// as before), on they show each slice view's outline in its colour, they
// follow set_view and linked picks, and a screenshot drawn in slices has
// the pixels of one drawn whole.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "PngPixels.h"
#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "TempConfig.h"

namespace obscura {
namespace {

using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using namespace std::chrono_literals;

// The still (raw, checksummed) answering a request_still, acknowledging
// every frame on the way; messages are left aside.
std::optional<ReceivedFrame> still(Client& c) {
    const std::uint32_t seq = c.send(p::RequestStill{});
    const auto deadline = std::chrono::steady_clock::now() + test::SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(100ms);
        if (!item) continue;
        auto* f = std::get_if<ReceivedFrame>(&*item);
        if (!f) continue;
        c.send(p::FrameAck{0, f->header.frameId, f->header.viewId});
        if (f->header.viewId == 0 && f->header.inputSeq == seq) return *f;
    }
    return std::nullopt;
}

// Pixels close to the colour `hex` blended at 0.9 over whatever is below
// (the outline's opacity), within a tolerance that a grey volume behind
// cannot meet: their mean row, and how many.
struct ColourPixels {
    int count = 0;
    double meanRow = 0.0;
};
ColourPixels pixelsOf(const std::vector<std::uint8_t>& rgba, int w, std::uint32_t hex) {
    const int r = (hex >> 16) & 0xff, g = (hex >> 8) & 0xff, b = hex & 0xff;
    ColourPixels out;
    for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
        const int dr = rgba[i] - r * 9 / 10, dg = rgba[i + 1] - g * 9 / 10,
                  db = rgba[i + 2] - b * 9 / 10;
        if (std::abs(dr) <= 26 && std::abs(dg) <= 26 && std::abs(db) <= 26 &&
            std::abs((dr - dg)) <= 6 && std::abs(dg - db) <= 6) {
            ++out.count;
            out.meanRow += static_cast<double>(i / 4 / static_cast<std::size_t>(w));
        }
    }
    if (out.count > 0) out.meanRow /= out.count;
    return out;
}
ColourPixels pixelsOf(const ReceivedFrame& raw, std::uint32_t hex) {
    return pixelsOf(raw.payload, static_cast<int>(raw.header.width), hex);
}

constexpr std::uint32_t AXIAL = 0xf5c542;
constexpr std::uint32_t CORONAL = 0x4ec9f5;

std::unique_ptr<Client> openPhantomWithViews(const test::ServerProcess& server, int size) {
    auto c = test::connectTo(server);
    p::Hello hello;
    hello.client = "slice-planes-test";
    hello.capabilities = {"views"};
    EXPECT_TRUE(c->handshake(hello).ok());
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    EXPECT_TRUE(c->waitMessage("dataset_opened", test::SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, static_cast<std::uint32_t>(size), static_cast<std::uint32_t>(size)});
    c->send(p::SetQuality{0, 0.5, 1.0, p::Encoding::Raw, 85});
    c->send(test::orbit(30.0, 30.0));
    return c;
}

p::SetView sliceView(const std::string& name, p::SliceKind kind) {
    p::SetView v;
    v.view = name;
    v.kind = kind;
    v.width = 32;
    v.height = 32;
    return v;
}

TEST(SlicePlanesGLTest, PlanesAreOffByDefaultAndFollowTheViews) {
    test::ServerProcess server({"--data", OBSCURA_DATA_DIR});
    ASSERT_TRUE(server.ok());
    auto c = openPhantomWithViews(server, 64);
    const auto before = still(*c);
    ASSERT_TRUE(before);
    ASSERT_TRUE(before->header.flags & p::FRAME_CHECKSUM);
    EXPECT_EQ(pixelsOf(*before, AXIAL).count, 0);

    // A slice view alone changes nothing in the 3D view.
    c->send(sliceView("axial", p::SliceKind::Axial));
    const auto withView = still(*c);
    ASSERT_TRUE(withView);
    EXPECT_EQ(withView->header.checksum, before->header.checksum);

    // On: the axial plane's outline in its colour.
    c->send(p::SetOverlays{0, true});
    const auto on = still(*c);
    ASSERT_TRUE(on);
    const ColourPixels axial = pixelsOf(*on, AXIAL);
    EXPECT_GT(axial.count, 30) << "no axial outline";
    EXPECT_NE(on->header.checksum, before->header.checksum);

    // The view moves 8 mm towards the feet (patient -z; this synthetic
    // volume keeps its index axes, so world -z, away from the camera, which
    // looks down from 30 degrees): the outline moves in the image.
    p::SetView moved = sliceView("axial", p::SliceKind::Axial);
    moved.center = p::Vec3{15.5, 15.5, 7.5};
    c->send(moved);
    const auto down = still(*c);
    ASSERT_TRUE(down);
    const ColourPixels axialDown = pixelsOf(*down, AXIAL);
    EXPECT_GT(axialDown.count, 30);
    EXPECT_GT(std::abs(axialDown.meanRow - axial.meanRow), 2.0);

    // A coronal view shows too; a pick on it moves the axial view back
    // through the picked point (linked), and its outline with it.
    c->send(sliceView("coronal", p::SliceKind::Coronal));
    const auto two = still(*c);
    ASSERT_TRUE(two);
    EXPECT_GT(pixelsOf(*two, CORONAL).count, 30) << "no coronal outline";
    c->send(p::Pick{0, 16, 16, "coronal"});  // the centre: patient z 15.5
    const auto picked = still(*c);
    ASSERT_TRUE(picked);
    // Back where it started, up to the pick's half pixel: closer to the
    // first outline than to the moved one by far.
    EXPECT_LT(std::abs(pixelsOf(*picked, AXIAL).meanRow - axial.meanRow),
              0.5 * std::abs(axialDown.meanRow - axial.meanRow));

    // Off again: exactly the frame without planes.
    c->send(p::SetOverlays{0, false});
    const auto off = still(*c);
    ASSERT_TRUE(off);
    EXPECT_EQ(off->header.checksum, before->header.checksum);
    EXPECT_EQ(server.stop(), 0);
}

// A 512^2 phong screenshot with planes, drawn in slices of a 20 ms budget
// by one server and whole by another: the same checksum.
TEST(SlicePlanesGLTest, SlicedScreenshotHasThePixelsOfAWholeOne) {
    std::vector<std::uint32_t> checksums;
    std::vector<p::SessionStats> stats;
    for (int budget : {20, -1}) {
        test::TempConfig config(nlohmann::json{{"slice_budget_ms", budget}});
        test::ServerProcess server({"--data", OBSCURA_DATA_DIR, "--config", config.path()});
        ASSERT_TRUE(server.ok());
        auto c = openPhantomWithViews(server, 512);
        p::SetMethod method;
        method.name = "phong";
        c->send(method);
        c->send(sliceView("axial", p::SliceKind::Axial));
        c->send(sliceView("sagittal", p::SliceKind::Sagittal));
        const std::uint32_t overlays = c->send(p::SetOverlays{0, true});
        // The final frame first, as SliceGLTest does: main's scheduler
        // loses a screenshot asked for while a final frame is still being
        // drawn in slices (seen here; reported, not fixed in this branch).
        const auto settle = std::chrono::steady_clock::now() + test::SESSION_TIMEOUT;
        for (bool final = false; !final && std::chrono::steady_clock::now() < settle;) {
            auto item = c->receive(100ms);
            auto* f = item ? std::get_if<ReceivedFrame>(&*item) : nullptr;
            if (!f) continue;
            c->send(p::FrameAck{0, f->header.frameId, f->header.viewId});
            final = f->header.viewId == 0 && (f->header.flags & p::FRAME_FINAL) &&
                    f->header.inputSeq >= overlays;
        }
        const std::uint32_t seq = c->send(p::Screenshot{});
        std::optional<ReceivedFrame> shot;
        const auto deadline = std::chrono::steady_clock::now() + test::SESSION_TIMEOUT;
        while (!shot && std::chrono::steady_clock::now() < deadline) {
            auto item = c->receive(100ms);
            if (item)
                if (auto* m = std::get_if<p::ServerMessage>(&*item))
                    if (auto* e = std::get_if<p::ErrorMessage>(m))
                        ADD_FAILURE() << "error: " << e->message;
            auto* f = item ? std::get_if<ReceivedFrame>(&*item) : nullptr;
            if (!f) continue;
            c->send(p::FrameAck{0, f->header.frameId, f->header.viewId});
            if ((f->header.flags & p::FRAME_SCREENSHOT) && f->header.inputSeq == seq) shot = *f;
        }
        ASSERT_TRUE(shot) << "no screenshot";
        checksums.push_back(shot->header.checksum);
        EXPECT_GT(pixelsOf(test::pngPixels(shot->payload), 512, AXIAL).count, 200)
            << "no axial outline in the screenshot";
        c->send(p::GetStats{});
        auto m = c->waitMessage("stats", test::SESSION_TIMEOUT);
        ASSERT_TRUE(m);
        auto* s = std::get_if<p::Stats>(&*m);
        ASSERT_TRUE(s && s->session);
        stats.push_back(*s->session);
        EXPECT_EQ(server.stop(), 0);
    }
    // Sliced: most turns on the render thread (slices of the final frame
    // and the screenshot) are far shorter than the frames (p50 of a few
    // dozen turns; their p95 is still the first, unsliced frame).
    std::printf("sliced: slice p50 %u us, render p95 %u us; whole: slice p50 %u us\n",
                stats[0].sliceP50Us, stats[0].renderP95Us, stats[1].sliceP50Us);
    EXPECT_LT(stats[0].sliceP50Us * 2, stats[0].renderP95Us) << "the frames were not sliced";
    EXPECT_EQ(checksums[0], checksums[1]) << "bands with planes differ from the whole frame";
}

}  // namespace
}  // namespace obscura
