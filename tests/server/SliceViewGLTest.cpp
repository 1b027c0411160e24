// Slice views, linked picking and measurements against a real obscura-server
// (PROTOCOL.md 4.3, docs/mpr.md): CT_pitch.nii.gz (an oblique NIfTI) and
// the 32^3 demo phantom (origin 0, identity axes, 1 mm voxels: voxel
// (i, j, k) has its centre at patient (i, j, k) mm).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "SessionTestSupport.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/render/RegionStatistics.h"
#include "obscura/render/SliceRenderer.h"
#include "obscura/volume/DemoVolumes.h"
#include "obscura/volume/VolumeLoader.h"
#include "support/GoldenImage.h"

namespace obscura {
namespace {

using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using namespace std::chrono_literals;

// What a session received: slice frames by view_id, 3D frames, messages.
// Every frame is acknowledged with its own view_id as it arrives (unless
// `ack` is off), as a client drawing them would.
struct Received {
    std::map<std::uint32_t, std::vector<ReceivedFrame>> slices;
    std::vector<ReceivedFrame> frames3d;
    std::vector<p::ServerMessage> messages;

    template <typename M>
    std::vector<M> all() const {
        std::vector<M> out;
        for (const auto& m : messages)
            if (auto* x = std::get_if<M>(&m)) out.push_back(*x);
        return out;
    }
    std::optional<p::ViewStateMessage> lastState(const std::string& view) const {
        std::optional<p::ViewStateMessage> out;
        for (const auto& s : all<p::ViewStateMessage>())
            if (s.view == view) out = s;
        return out;
    }
    std::optional<p::ErrorMessage> errorFor(std::uint32_t seq) const {
        for (const auto& e : all<p::ErrorMessage>())
            if (e.seq == seq) return e;
        return std::nullopt;
    }
};

// Collects until `done(received)` holds or the timeout passes.
template <typename Done>
Received collect(Client& c, Done done, bool ack = true,
                 std::chrono::milliseconds timeout = test::SESSION_TIMEOUT) {
    Received r;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done(r) && std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(100ms);
        if (!item) continue;
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
            const std::uint16_t view = frame->header.viewId;
            if (ack) c.send(p::FrameAck{0, frame->header.frameId, view});
            if (view == 0)
                r.frames3d.push_back(std::move(*frame));
            else
                r.slices[view].push_back(std::move(*frame));
        } else if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            r.messages.push_back(std::move(*m));
        }
    }
    return r;
}

std::unique_ptr<Client> openWithViews(const test::ServerProcess& server, const std::string& id,
                                      p::Welcome* welcome = nullptr) {
    auto c = test::connectTo(server);
    p::Hello hello;
    hello.client = "slice-view-test";
    hello.capabilities = {"views"};
    auto w = c->handshake(hello);
    EXPECT_TRUE(w.ok());
    if (w.ok() && welcome) *welcome = *w;
    c->send(p::OpenDataset{0, id});
    EXPECT_TRUE(c->waitMessage("dataset_opened", test::SESSION_TIMEOUT).has_value());
    c->send(p::SetViewport{0, 32, 32});
    return c;
}

p::SetView view(const std::string& name, p::SliceKind kind, std::uint32_t w, std::uint32_t h) {
    p::SetView v;
    v.view = name;
    v.kind = kind;
    v.width = w;
    v.height = h;
    return v;
}

class SliceViewGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        server = std::make_unique<test::ServerProcess>(
            std::vector<std::string>{"--data", OBSCURA_DATA_DIR});
        ASSERT_TRUE(server->ok());
    }
    void TearDown() override { EXPECT_EQ(server->stop(), 0) << "server did not stop cleanly"; }
    std::unique_ptr<test::ServerProcess> server;
};

// Axial 128x128 at window 200 / level 110 through the volume centre is the
// request of SliceGoldenTest's golden: the frame must match it with the
// same tolerance (at most 0.2 % of pixels off by more than 1 grey level,
// mean |diff| <= 0.1). Coronal and oblique views stream beside it with
// their own view_id, size and frame ids.
TEST_F(SliceViewGLTest, ViewsStreamTheirOwnFramesAndTheAxialMatchesTheGolden) {
    p::Welcome welcome;
    auto c = openWithViews(*server, "CT_pitch.nii.gz", &welcome);
    const auto& features = welcome.capabilities.features;
    EXPECT_NE(std::find(features.begin(), features.end(), "views"), features.end());
    EXPECT_EQ(welcome.capabilities.limits.maxViews, 8u);
    c->send(p::SetQuality{0, 0.5, 1.0, p::Encoding::Raw, 85});
    p::SetView axial = view("axial", p::SliceKind::Axial, 128, 128);
    axial.window = 200.0;
    axial.level = 110.0;
    c->send(axial);
    c->send(view("coronal", p::SliceKind::Coronal, 96, 64));
    p::SetView oblique = view("obl", p::SliceKind::Oblique, 80, 60);
    oblique.normal = p::Vec3{0.0, 0.5, -1.0};
    oblique.slabMm = 6.0;
    oblique.slabMode = p::SlabMode::Mip;
    c->send(oblique);
    Received r = collect(*c, [](const Received& x) {
        return x.slices.size() == 3 && !x.frames3d.empty() &&
               std::all_of(x.slices.begin(), x.slices.end(),
                           [](const auto& s) { return !s.second.empty(); });
    });
    const auto a = r.lastState("axial");
    const auto co = r.lastState("coronal");
    const auto ob = r.lastState("obl");
    ASSERT_TRUE(a && co && ob);
    EXPECT_NE(a->viewId, co->viewId);
    EXPECT_NE(co->viewId, ob->viewId);
    EXPECT_EQ(a->labels, (std::array<std::string, 4>{"R", "L", "A", "P"}));
    EXPECT_EQ(co->labels, (std::array<std::string, 4>{"R", "L", "S", "I"}));
    EXPECT_GT(ob->slabSamples, 1u);
    // Each view saw where the other two cut it.
    EXPECT_EQ(a->referenceLines.size(), 2u);
    ASSERT_EQ(r.slices.size(), 3u);
    const std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> sizes = {
        {a->viewId, {128, 128}}, {co->viewId, {96, 64}}, {ob->viewId, {80, 60}}};
    for (const auto& [id, frames] : r.slices) {
        ASSERT_TRUE(sizes.count(id)) << "frame of unknown view_id " << id;
        const p::FrameHeader& h = frames.front().header;
        EXPECT_EQ(h.headerSize, p::FRAME_HEADER_VIEWS_SIZE);
        EXPECT_EQ(h.frameId, 1u);  // frame ids count per view
        EXPECT_EQ(h.width, sizes.at(id).first);
        EXPECT_EQ(h.height, sizes.at(id).second);
        EXPECT_TRUE(h.flags & p::FRAME_FINAL);
        ASSERT_TRUE(h.flags & p::FRAME_CHECKSUM);
        EXPECT_TRUE(p::checksumMatches(h, frames.front().payload));
        // For the record (docs/mpr.md), not a timed assertion.
        std::printf("slice view %u: %ux%u render %u us encode %u us\n", id, h.width, h.height,
                    h.renderUs, h.encodeUs);
    }
    // The 3D view keeps its 48-byte header.
    EXPECT_EQ(r.frames3d.front().header.headerSize, p::FRAME_HEADER_SIZE);

    Frame frame;
    frame.width = 128;
    frame.height = 128;
    frame.rgba = r.slices[a->viewId].front().payload;
    EXPECT_EQ(test::checkGolden("ct_pitch_mpr_axial", frame, {0.1, 0.002, 1}), "");

    // PNG is lossless too: checksummed, and the same pixels as the CPU renderer.
    c->send(p::SetQuality{0, 0.5, 1.0, p::Encoding::Png, 85});
    p::SetView moved = view("coronal", p::SliceKind::Coronal, 96, 64);
    moved.center = p::Vec3{co->center[0], co->center[1] + 10.0, co->center[2]};
    c->send(moved);
    Received png = collect(*c, [&](const Received& x) { return x.slices.count(co->viewId) > 0; });
    ASSERT_TRUE(png.slices.count(co->viewId));
    const p::FrameHeader& ph = png.slices[co->viewId].front().header;
    EXPECT_EQ(ph.encoding, p::Encoding::Png);
    EXPECT_EQ(ph.frameId, 2u);
    auto volume = loadVolume(std::string(OBSCURA_DATA_DIR) + "/CT_pitch.nii.gz");
    ASSERT_TRUE(volume.ok());
    const auto state = png.lastState("coronal");
    ASSERT_TRUE(state);
    SliceRequest expected;
    expected.plane.center = {state->center[0], state->center[1], state->center[2]};
    expected.plane.normal = {state->normal[0], state->normal[1], state->normal[2]};
    expected.plane.up = {state->up[0], state->up[1], state->up[2]};
    expected.plane.fovMm = {state->fov * 96.0 / 64.0, state->fov};
    expected.plane.sizePx = {96, 64};
    expected.window = state->window;
    expected.level = state->level;
    auto image = renderSlice(*volume, expected);
    ASSERT_TRUE(image.ok());
    // The checksum is over the decoded pixels: equal pixels, equal CRC.
    EXPECT_EQ(ph.checksum, p::crc32(image->toRgba()));
}

// Picking a pixel of the axial view moves the coronal and sagittal views
// through the picked patient point (each along its own normal) and sends
// them new frames; the axial view stays.
TEST_F(SliceViewGLTest, LinkedPickMovesTheOtherViews) {
    auto c = openWithViews(*server, "demo:phantom:32");
    c->send(view("axial", p::SliceKind::Axial, 64, 64));
    c->send(view("coronal", p::SliceKind::Coronal, 64, 64));
    c->send(view("sagittal", p::SliceKind::Sagittal, 64, 64));
    p::SetView unlinked = view("fixed", p::SliceKind::Sagittal, 32, 32);
    unlinked.link = false;
    c->send(unlinked);
    Received first = collect(*c, [](const Received& x) { return x.slices.size() == 4; });
    const auto axial = first.lastState("axial");
    ASSERT_TRUE(axial);
    ASSERT_EQ(first.slices.size(), 4u);
    // Pixel (40, 20) of the axial view, through pixel_to_patient.
    const double u = 40.5, v = 20.5;
    p::Vec3 want{};
    for (int i = 0; i < 3; ++i)
        want[i] = axial->topLeft[i] + u * axial->stepX[i] + v * axial->stepY[i];
    const std::uint32_t seq = c->send(p::Pick{0, 40, 20, "axial"});
    Received r = collect(*c, [&](const Received& x) {
        return x.lastState("coronal") && x.lastState("sagittal") && x.slices.size() >= 2;
    });
    const auto results = r.all<p::PickResult>();
    ASSERT_EQ(results.size(), 1u);
    const auto& hit = results.front();
    EXPECT_EQ(hit.seq, seq);
    EXPECT_EQ(hit.view, "axial");
    ASSERT_TRUE(hit.hit);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(hit.position[i], want[i], 1e-9);
    // The voxel holding the point (centres at integer mm) and its value.
    const Volume phantom = makeSheppLoganPhantom(32);
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(hit.voxel[i], static_cast<std::uint32_t>(std::lround(want[i])));
    const auto coronal = r.lastState("coronal");
    const auto sagittal = r.lastState("sagittal");
    ASSERT_TRUE(coronal && sagittal);
    EXPECT_EQ(coronal->seq, seq);
    EXPECT_NEAR(coronal->center[1], want[1], 1e-9);   // coronal planes are y = const
    EXPECT_NEAR(sagittal->center[0], want[0], 1e-9);  // sagittal planes are x = const
    EXPECT_FALSE(r.lastState("fixed") && r.lastState("fixed")->center[0] == want[0]);
    // New frames for the moved views, none needed for the picked one.
    EXPECT_TRUE(r.slices.count(coronal->viewId));
    EXPECT_TRUE(r.slices.count(sagittal->viewId));
    EXPECT_EQ(r.slices.count(axial->viewId), 0u);
    // The axial view's reference line of the coronal view is now the row of
    // the picked point (coronal cuts it along y = const, which is a row).
    const auto axialNow = r.lastState("axial");
    ASSERT_TRUE(axialNow);
    bool found = false;
    for (const auto& line : axialNow->referenceLines)
        if (line.view == "coronal") {
            found = true;
            EXPECT_NEAR(line.from[1], v, 1e-6);
            EXPECT_NEAR(line.to[1], v, 1e-6);
        }
    EXPECT_TRUE(found);
}

// distance, angle, value and region on the phantom's known grid; pixel
// points go through the view's pixel_to_patient.
TEST_F(SliceViewGLTest, MeasurementsInPatientSpace) {
    auto c = openWithViews(*server, "demo:phantom:32");
    c->send(view("axial", p::SliceKind::Axial, 64, 64));
    Received setup = collect(*c, [](const Received& x) { return !x.slices.empty(); });
    const auto axial = setup.lastState("axial");
    ASSERT_TRUE(axial);
    const double mmPerPixel =
        std::sqrt(axial->stepX[0] * axial->stepX[0] + axial->stepX[1] * axial->stepX[1] +
                  axial->stepX[2] * axial->stepX[2]);

    auto measure = [&](p::Measure m) {
        const std::uint32_t seq = c->send(std::move(m));
        Received r = collect(*c, [&](const Received& x) {
            for (const auto& mm : x.all<p::Measurement>())
                if (mm.seq == seq) return true;
            return x.errorFor(seq).has_value();
        });
        for (const auto& mm : r.all<p::Measurement>())
            if (mm.seq == seq) return std::optional<p::Measurement>(mm);
        if (auto e = r.errorFor(seq)) ADD_FAILURE() << e->message;
        return std::optional<p::Measurement>();
    };

    auto d = measure(p::Measure{0,
                                p::MeasureKind::Distance,
                                {p::Vec3{1, 2, 3}, p::Vec3{4, 6, 15}},
                                std::nullopt,
                                p::Interpolation::Trilinear,
                                "d1"});
    ASSERT_TRUE(d && d->distanceMm);
    EXPECT_EQ(d->id, "d1");
    EXPECT_NEAR(*d->distanceMm, 13.0, 1e-12);  // 3-4-12-13
    // Ten pixels along a row of the axial view.
    auto dp = measure(p::Measure{0,
                                 p::MeasureKind::Distance,
                                 {p::ViewPixel{"axial", 10, 30}, p::ViewPixel{"axial", 20, 30}},
                                 std::nullopt,
                                 p::Interpolation::Trilinear,
                                 ""});
    ASSERT_TRUE(dp && dp->distanceMm);
    EXPECT_NEAR(*dp->distanceMm, 10.0 * mmPerPixel, 1e-9);
    auto a = measure(p::Measure{0,
                                p::MeasureKind::Angle,
                                {p::Vec3{5, 0, 0}, p::Vec3{0, 0, 0}, p::Vec3{3, 3, 0}},
                                std::nullopt,
                                p::Interpolation::Trilinear,
                                "a"});
    ASSERT_TRUE(a && a->angleDegrees);
    EXPECT_NEAR(*a->angleDegrees, 45.0, 1e-9);
    const Volume phantom = makeSheppLoganPhantom(32);
    auto val = measure(p::Measure{0,
                                  p::MeasureKind::Value,
                                  {p::Vec3{16.2, 9.9, 20.0}},
                                  std::nullopt,
                                  p::Interpolation::Nearest,
                                  ""});
    ASSERT_TRUE(val && val->value && val->voxel);
    EXPECT_EQ(*val->voxel, (std::array<std::uint32_t, 3>{16, 10, 20}));
    EXPECT_EQ(*val->value, phantom.valueAt(16, 10, 20));
    EXPECT_EQ(val->unit, "");  // synthetic, not CT
    // A sphere of radius 3 mm round a voxel centre holds the 123 lattice
    // points of norm <= 3; its statistics are the library's over the same grid.
    p::MeasureRegion sphere{p::RegionShape::Sphere, {16, 16, 16}, 3.0, {}, std::nullopt};
    auto rs = measure(
        p::Measure{0, p::MeasureKind::Region, {}, sphere, p::Interpolation::Trilinear, "r"});
    ASSERT_TRUE(rs && rs->count && rs->mean && rs->stddev);
    EXPECT_EQ(*rs->count, 123u);
    auto lib = regionStatistics(phantom, SphereRegion{{16, 16, 16}, 3.0});
    ASSERT_TRUE(lib.ok());
    EXPECT_DOUBLE_EQ(*rs->mean, lib->mean);
    EXPECT_DOUBLE_EQ(*rs->stddev, lib->stddev);
    EXPECT_DOUBLE_EQ(*rs->min, lib->min);
    EXPECT_DOUBLE_EQ(*rs->max, lib->max);
    EXPECT_NEAR(*rs->volumeMm3, 123.0, 1e-9);
    // A 2x2x2 mm box (half size 1) round a voxel centre: 27 voxels.
    p::MeasureRegion box{p::RegionShape::Box, {10, 12, 14}, 0, {1, 1, 1}, std::nullopt};
    auto rb =
        measure(p::Measure{0, p::MeasureKind::Region, {}, box, p::Interpolation::Trilinear, ""});
    ASSERT_TRUE(rb && rb->count);
    EXPECT_EQ(*rb->count, 27u);

    // Regions drawn on the axial view (two pixel points): the server's
    // statistics equal the library's for the region the points give.
    p::MeasureRegion drawnSphere;
    drawnSphere.shape = p::RegionShape::Sphere;
    drawnSphere.fromPoints = true;
    auto ds = measure(p::Measure{0,
                                 p::MeasureKind::Region,
                                 {p::ViewPixel{"axial", 32, 32}, p::ViewPixel{"axial", 32, 40}},
                                 drawnSphere,
                                 p::Interpolation::Trilinear,
                                 "s"});
    ASSERT_TRUE(ds && ds->count && ds->mean && ds->points.size() == 2);
    const glm::dvec3 centre(ds->points[0][0], ds->points[0][1], ds->points[0][2]);
    const glm::dvec3 rim(ds->points[1][0], ds->points[1][1], ds->points[1][2]);
    EXPECT_NEAR(glm::length(rim - centre), 8.0 * mmPerPixel, 1e-9);
    auto libSphere = regionStatistics(phantom, SphereRegion{centre, glm::length(rim - centre)});
    ASSERT_TRUE(libSphere.ok());
    EXPECT_EQ(*ds->count, libSphere->count);
    EXPECT_DOUBLE_EQ(*ds->mean, libSphere->mean);
    // A box from two corners lies along the view (right +x, up -y, normal
    // -z), one voxel (1 mm) deep by default, or depth_mm.
    p::MeasureRegion drawnBox;
    drawnBox.shape = p::RegionShape::Box;
    drawnBox.fromPoints = true;
    const p::Measure boxOnAxial{0,
                                p::MeasureKind::Region,
                                {p::ViewPixel{"axial", 20, 22}, p::ViewPixel{"axial", 31, 40}},
                                drawnBox,
                                p::Interpolation::Trilinear,
                                "b"};
    auto db = measure(boxOnAxial);
    ASSERT_TRUE(db && db->count && db->mean && db->points.size() == 2);
    const glm::dvec3 c0(db->points[0][0], db->points[0][1], db->points[0][2]);
    const glm::dvec3 c1(db->points[1][0], db->points[1][1], db->points[1][2]);
    const glm::dmat3 axes(glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, -1));
    const auto libBox = [&](double depth) {
        const glm::dvec3 half(0.5 * std::abs(c1.x - c0.x), 0.5 * std::abs(c1.y - c0.y),
                              0.5 * depth);
        return regionStatistics(phantom, BoxRegion{0.5 * (c0 + c1), half, axes});
    };
    ASSERT_TRUE(libBox(1.0).ok());
    EXPECT_EQ(*db->count, libBox(1.0)->count);
    EXPECT_GT(*db->count, 0u);
    EXPECT_DOUBLE_EQ(*db->mean, libBox(1.0)->mean);
    p::Measure deeper = boxOnAxial;
    deeper.region->depthMm = 5.0;
    auto dd = measure(deeper);
    ASSERT_TRUE(dd && dd->count);
    EXPECT_EQ(*dd->count, libBox(5.0)->count);
    EXPECT_GT(*dd->count, *db->count);
}

std::optional<p::ErrorMessage> refusal(Client& c, p::ClientMessage m) {
    const std::uint32_t seq = c.send(std::move(m));
    Received r = collect(c, [&](const Received& x) {
        if (x.errorFor(seq)) return true;
        for (const auto& v : x.all<p::ViewStateMessage>())
            if (v.seq == seq) return true;
        return false;
    });
    return r.errorFor(seq);
}

// Hostile requests are refused with the field at fault and change nothing;
// a client that never acks gets at most max_frames_in_flight frames of a
// view, and the newest state once it acks (latest wins); the server goes on
// serving and stops cleanly.
TEST_F(SliceViewGLTest, HostileRequestsAreRefusedAndWorkStaysBounded) {
    {
        // Without the capability: bad_state.
        auto plain = test::connectTo(*server);
        ASSERT_TRUE(plain->handshake().ok());
        plain->send(p::OpenDataset{0, "demo:phantom:32"});
        ASSERT_TRUE(plain->waitMessage("dataset_opened", test::SESSION_TIMEOUT));
        auto e = refusal(*plain, view("a", p::SliceKind::Axial, 32, 32));
        ASSERT_TRUE(e);
        EXPECT_EQ(e->code, p::ErrorCode::BadState);
    }
    auto c = openWithViews(*server, "CT_pitch.nii.gz");
    auto expectRefused = [&](p::ClientMessage m, p::ErrorCode code, const std::string& field) {
        auto e = refusal(*c, std::move(m));
        ASSERT_TRUE(e) << "accepted: " << field;
        EXPECT_EQ(p::toString(e->code), p::toString(code)) << e->message;
        EXPECT_EQ(e->field, field) << e->message;
    };
    // 1000 mm of slab at 0.8 mm spacing: over 512 samples.
    p::SetView thick = view("thick", p::SliceKind::Axial, 64, 64);
    thick.slabMm = 1000.0;
    expectRefused(thick, p::ErrorCode::TooLarge, "slab_mm");
    // 4096^2 pixels x 14 slab samples: over max_slice_samples.
    p::SetView huge = view("huge", p::SliceKind::Axial, 4096, 4096);
    huge.slabMm = 10.0;
    expectRefused(huge, p::ErrorCode::TooLarge, "width");
    // An oblique normal along the kept (axial) up.
    p::SetView parallel = view("par", p::SliceKind::Oblique, 64, 64);
    parallel.normal = p::Vec3{0.0, -1.0, 0.0};
    expectRefused(parallel, p::ErrorCode::BadValue, "normal");
    expectRefused(p::Pick{0, 1, 1, "nope"}, p::ErrorCode::NotFound, "view");
    expectRefused(p::RemoveView{0, "nope"}, p::ErrorCode::NotFound, "view");
    expectRefused(p::FrameAck{0, 5, 9}, p::ErrorCode::BadValue, "frame_id");
    expectRefused(p::Measure{0,
                             p::MeasureKind::Value,
                             {p::ViewPixel{"nope", 1, 1}},
                             std::nullopt,
                             p::Interpolation::Trilinear,
                             ""},
                  p::ErrorCode::NotFound, "points[0].view");
    expectRefused(p::Measure{0,
                             p::MeasureKind::Value,
                             {p::Vec3{1e5, 0, 0}},
                             std::nullopt,
                             p::Interpolation::Trilinear,
                             ""},
                  p::ErrorCode::OutOfRange, "points[0]");
    // Regions from two points: a box needs two pixels of one view, a sphere
    // a rim apart from its centre.
    p::MeasureRegion fromPoints;
    fromPoints.shape = p::RegionShape::Box;
    fromPoints.fromPoints = true;
    expectRefused(p::Measure{0,
                             p::MeasureKind::Region,
                             {p::Vec3{0, 0, 0}, p::Vec3{5, 5, 0}},
                             fromPoints,
                             p::Interpolation::Trilinear,
                             ""},
                  p::ErrorCode::BadValue, "points");
    fromPoints.shape = p::RegionShape::Sphere;
    expectRefused(p::Measure{0,
                             p::MeasureKind::Region,
                             {p::Vec3{1, 2, 3}, p::Vec3{1, 2, 3}},
                             fromPoints,
                             p::Interpolation::Trilinear,
                             ""},
                  p::ErrorCode::BadValue, "points");
    // Bad vectors never get past the decoder.
    c->sendText(R"({"type":"set_view","seq":500,"view":"v","kind":"oblique","normal":[0,0,0]})");
    Received bad = collect(*c, [](const Received& x) { return x.errorFor(500).has_value(); });
    ASSERT_TRUE(bad.errorFor(500));
    EXPECT_EQ(bad.errorFor(500)->field, "normal");
    c->send(p::GetStats{501});  // the client's seq moves on past 500
    // max_views (8) views, then a ninth is too_large.
    for (int i = 0; i < 8; ++i) c->send(view("v" + std::to_string(i), p::SliceKind::Axial, 16, 16));
    expectRefused(view("v8", p::SliceKind::Axial, 16, 16), p::ErrorCode::TooLarge, "view");

    // Never acking: one view changed ten times yields at most two frames.
    auto slow = openWithViews(*server, "demo:phantom:32");
    for (int i = 0; i < 10; ++i) {
        p::SetView w = view("w", p::SliceKind::Axial, 32, 32);
        w.window = 10.0 + i;
        slow->send(w);
    }
    Received unacked = collect(
        *slow, [](const Received&) { return false; }, false, 3s);
    ASSERT_EQ(unacked.slices.size(), 1u);
    const auto& frames = unacked.slices.begin()->second;
    EXPECT_LE(frames.size(), 2u);
    const std::uint32_t id = unacked.slices.begin()->first;
    const std::uint32_t newest = unacked.lastState("w")->seq;
    EXPECT_EQ(unacked.lastState("w")->window, 19.0);
    // Latest wins: the last frame drawn is the newest state, at once or,
    // when the window was full, once the client acks.
    std::uint32_t lastDrawn = frames.back().header.inputSeq;
    if (lastDrawn != newest) {
        slow->send(p::FrameAck{0, frames.back().header.frameId, id});
        Received after = collect(*slow, [&](const Received& x) { return x.slices.count(id) > 0; });
        ASSERT_TRUE(after.slices.count(id));
        lastDrawn = after.slices[id].back().header.inputSeq;
    }
    EXPECT_EQ(lastDrawn, newest);
    // The first session still works.
    auto e = refusal(*c, view("v0", p::SliceKind::Coronal, 16, 16));
    EXPECT_FALSE(e) << e->message;
}

}  // namespace
}  // namespace obscura
