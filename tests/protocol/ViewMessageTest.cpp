// set_view, remove_view, measure and the slice-view members of hello, pick
// and frame_ack: every field is bounded by the decoder (hostile input), and
// view_state / measurement from a server are checked too.
#include <string>

#include <gtest/gtest.h>

#include "DecoderTestSupport.h"
#include "obscura/protocol/ViewFields.h"

namespace obscura::protocol {
namespace {

using test::clientOk;
using E = ErrorCode;

std::string setView(const std::string& fields) {
    return R"({"type":"set_view","seq":1,"view":"ax","kind":"axial")" +
           (fields.empty() ? "" : "," + fields) + "}";
}

std::string measure(const std::string& fields) {
    return R"({"type":"measure","seq":1,)" + fields + "}";
}

TEST(ViewFields, NamesAreShortLowercaseTokens) {
    EXPECT_TRUE(isViewName("axial"));
    EXPECT_TRUE(isViewName("obl_2-b"));
    EXPECT_TRUE(isViewName(std::string(32, 'a')));
    EXPECT_FALSE(isViewName(std::string(33, 'a')));
    EXPECT_FALSE(isViewName(""));
    EXPECT_FALSE(isViewName("Axial"));
    EXPECT_FALSE(isViewName("a b"));
    EXPECT_FALSE(isViewName("../x"));
    EXPECT_FALSE(isViewName("a\n"));
}

TEST(SetViewDecoder, FillsDefaultsAndKeepsGivenGeometry) {
    const auto m = std::get<SetView>(clientOk(setView(R"("center":[1,2,3],"window":400)")));
    EXPECT_EQ(m.view, "ax");
    EXPECT_EQ(m.kind, SliceKind::Axial);
    ASSERT_TRUE(m.center);
    EXPECT_EQ((*m.center)[2], 3.0);
    EXPECT_FALSE(m.normal);
    EXPECT_FALSE(m.fov);
    EXPECT_EQ(m.window, 400.0);
    EXPECT_FALSE(m.level);
    EXPECT_EQ(m.slabMm, 0.0);
    EXPECT_EQ(m.slabMode, SlabMode::Average);
    EXPECT_EQ(m.width, 256u);
    EXPECT_TRUE(m.link);
}

TEST(SetViewDecoder, RefusesHostileFields) {
    EXPECT_CLIENT_REFUSED(R"({"type":"set_view","seq":1,"view":"3d","kind":"axial"})", E::BadValue,
                          "view");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_view","seq":1,"view":"A/B","kind":"axial"})", E::BadValue,
                          "view");
    EXPECT_CLIENT_REFUSED(
        R"({"type":"set_view","seq":1,"view":")" + std::string(33, 'a') + R"(","kind":"axial"})",
        E::BadValue, "view");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_view","seq":1,"view":"a","kind":"3d"})", E::BadValue,
                          "kind");
    EXPECT_CLIENT_REFUSED(R"({"type":"set_view","seq":1,"kind":"axial"})", E::MissingField, "view");
    EXPECT_CLIENT_REFUSED(setView(R"("normal":[0,0,0])"), E::BadValue, "normal");
    EXPECT_CLIENT_REFUSED(setView(R"("normal":[0,0,1e300])"), E::OutOfRange, "normal[2]");
    EXPECT_CLIENT_REFUSED(setView(R"("normal":[0,0,1],"up":[0,0,-2])"), E::BadValue, "up");
    EXPECT_CLIENT_REFUSED(setView(R"("up":[0,0])"), E::BadValue, "up");
    EXPECT_CLIENT_REFUSED(setView(R"("center":[1,2,"x"])"), E::BadValue, "center[2]");
    EXPECT_CLIENT_REFUSED(setView(R"("center":[1,2,3e7])"), E::OutOfRange, "center[2]");
    EXPECT_CLIENT_REFUSED(setView(R"("fov":0)"), E::OutOfRange, "fov");
    EXPECT_CLIENT_REFUSED(setView(R"("fov":1e6)"), E::OutOfRange, "fov");
    EXPECT_CLIENT_REFUSED(setView(R"("slab_mm":-1)"), E::OutOfRange, "slab_mm");
    EXPECT_CLIENT_REFUSED(setView(R"("slab_mm":1e9)"), E::OutOfRange, "slab_mm");
    EXPECT_CLIENT_REFUSED(setView(R"("slab_mode":"max")"), E::BadValue, "slab_mode");
    EXPECT_CLIENT_REFUSED(setView(R"("window":0)"), E::OutOfRange, "window");
    EXPECT_CLIENT_REFUSED(setView(R"("window":-5)"), E::OutOfRange, "window");
    EXPECT_CLIENT_REFUSED(setView(R"("level":1e300)"), E::OutOfRange, "level");
    EXPECT_CLIENT_REFUSED(setView(R"("width":0)"), E::OutOfRange, "width");
    EXPECT_CLIENT_REFUSED(setView(R"("width":100000)"), E::OutOfRange, "width");
    EXPECT_CLIENT_REFUSED(setView(R"("height":1.5)"), E::BadValue, "height");
    EXPECT_CLIENT_REFUSED(setView(R"("link":1)"), E::BadValue, "link");
    Limits small;
    small.maxPixels = 1000;
    auto r = decodeClientMessage(setView(R"("width":100,"height":100)"), small);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, E::TooLarge);
}

TEST(MeasureDecoder, PointsByKindAndPixelPoints) {
    const auto d = std::get<Measure>(
        clientOk(measure(R"("kind":"distance","points":[[0,0,0],{"view":"ax","x":3.5,"y":4}])")));
    ASSERT_EQ(d.points.size(), 2u);
    EXPECT_EQ(std::get<ViewPixel>(d.points[1]).x, 3.5);
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"distance","points":[[0,0,0]])"), E::BadValue,
                          "points");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"angle","points":[[0,0,0],[1,0,0]])"), E::BadValue,
                          "points");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value")"), E::MissingField, "points");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":["x"])"), E::BadValue, "points[0]");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":[{"view":"ax","x":-1,"y":0}])"),
                          E::OutOfRange, "points[0].x");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":[{"view":"A B","x":1,"y":0}])"),
                          E::BadValue, "points[0].view");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":[[0,0,1e99]])"), E::OutOfRange,
                          "points[0][2]");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"volume")"), E::BadValue, "kind");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":[[0,0,0]],"id":"a\u0007")"),
                          E::BadValue, "id");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"value","points":[[0,0,0]],"region":{})"), E::BadValue,
                          "region");
}

TEST(MeasureDecoder, RegionsAreBounded) {
    const auto s = std::get<Measure>(clientOk(
        measure(R"("kind":"region","region":{"shape":"sphere","center":[1,2,3],"radius":5})")));
    ASSERT_TRUE(s.region);
    EXPECT_EQ(s.region->radius, 5.0);
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"region")"), E::MissingField, "region");
    EXPECT_CLIENT_REFUSED(
        measure(R"("kind":"region","region":{"shape":"sphere","center":[0,0,0],"radius":0})"),
        E::OutOfRange, "region.radius");
    EXPECT_CLIENT_REFUSED(
        measure(R"("kind":"region","region":{"shape":"sphere","center":[0,0,0],"radius":1e7})"),
        E::OutOfRange, "region.radius");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"region","region":{"shape":"box","center":[0,0,0]})"),
                          E::MissingField, "region.half_size");
    EXPECT_CLIENT_REFUSED(
        measure(
            R"("kind":"region","region":{"shape":"box","center":[0,0,0],"half_size":[1,1,-1]})"),
        E::OutOfRange, "region.half_size[2]");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"region","region":{"shape":"box","center":[0,0,0],)"
                                  R"("half_size":[1,1,1],"axes":[[1,0,0],[2,0,0],[0,0,1]]})"),
                          E::BadValue, "region.axes");
    EXPECT_CLIENT_REFUSED(measure(R"("kind":"region","region":{"shape":"box","center":[0,0,0],)"
                                  R"("half_size":[1,1,1],"axes":[[1,0,0],[0,1,0]]})"),
                          E::BadValue, "region.axes");
    EXPECT_CLIENT_REFUSED(
        measure(R"("kind":"region","points":[[0,0,0]],"region":{"shape":"sphere",)"
                R"("center":[0,0,0],"radius":1})"),
        E::BadValue, "points");
}

TEST(MeasureDecoder, RegionsFromTwoPoints) {
    const auto s = std::get<Measure>(
        clientOk(measure(R"("kind":"region","points":[{"view":"ax","x":10,"y":20},)"
                         R"({"view":"ax","x":14,"y":20}],"region":{"shape":"sphere"})")));
    ASSERT_TRUE(s.region);
    EXPECT_TRUE(s.region->fromPoints);
    EXPECT_EQ(s.points.size(), 2u);
    const auto b = std::get<Measure>(
        clientOk(measure(R"("kind":"region","points":[[0,0,0],{"view":"ax","x":1,"y":2}],)"
                         R"("region":{"shape":"box","depth_mm":2.5})")));
    ASSERT_TRUE(b.region && b.region->depthMm);
    EXPECT_EQ(*b.region->depthMm, 2.5);
    const auto noDepth = std::get<Measure>(clientOk(
        measure(R"("kind":"region","points":[[0,0,0],[1,1,0]],"region":{"shape":"box"})")));
    EXPECT_FALSE(noDepth.region->depthMm);
    const std::string two = R"("kind":"region","points":[[0,0,0],[1,0,0]],)";
    EXPECT_CLIENT_REFUSED(measure(two + R"("region":{"shape":"sphere","radius":1})"), E::BadValue,
                          "region.radius");
    EXPECT_CLIENT_REFUSED(measure(two + R"("region":{"shape":"box","center":[0,0,0]})"),
                          E::BadValue, "region.center");
    EXPECT_CLIENT_REFUSED(measure(two + R"("region":{"shape":"sphere","depth_mm":1})"), E::BadValue,
                          "region.depth_mm");
    EXPECT_CLIENT_REFUSED(measure(two + R"("region":{"shape":"box","depth_mm":-1})"), E::OutOfRange,
                          "region.depth_mm");
    EXPECT_CLIENT_REFUSED(measure(two + R"("region":{"shape":"box","depth_mm":1e7})"),
                          E::OutOfRange, "region.depth_mm");
    EXPECT_CLIENT_REFUSED(
        measure(R"("kind":"region","points":[[0,0,0],[1,0,0],[2,0,0]],"region":{"shape":"box"})"),
        E::TooLarge, "points");
}

TEST(ViewMembers, HelloPickAndFrameAck) {
    const auto h = std::get<Hello>(
        clientOk(R"({"type":"hello","seq":1,"protocol_version":1,"capabilities":["views","x"]})"));
    EXPECT_EQ(h.capabilities, (std::vector<std::string>{"views", "x"}));
    std::string many = R"({"type":"hello","seq":1,"protocol_version":1,"capabilities":[)";
    for (std::size_t i = 0; i <= MAX_HELLO_CAPABILITIES; ++i) many += (i ? ",\"a\"" : "\"a\"");
    EXPECT_CLIENT_REFUSED(many + "]}", E::TooLarge, "capabilities");
    EXPECT_CLIENT_REFUSED(R"({"type":"hello","seq":1,"protocol_version":1,"capabilities":[""]})",
                          E::BadValue, "capabilities[0]");
    EXPECT_EQ(std::get<Pick>(clientOk(R"({"type":"pick","seq":1,"x":1,"y":2,"view":"ax"})")).view,
              "ax");
    EXPECT_CLIENT_REFUSED(R"({"type":"pick","seq":1,"x":1,"y":2,"view":"AX"})", E::BadValue,
                          "view");
    EXPECT_EQ(
        std::get<FrameAck>(clientOk(R"({"type":"frame_ack","seq":1,"frame_id":3,"view_id":4})"))
            .viewId,
        4u);
    EXPECT_CLIENT_REFUSED(R"({"type":"frame_ack","seq":1,"frame_id":3,"view_id":65536})",
                          E::OutOfRange, "view_id");
}

TEST(ViewServerMessages, ViewStateAndMeasurementAreChecked) {
    const std::string good =
        R"({"type":"view_state","seq":1,"view":"ax","view_id":1,"kind":"axial","center":[0,0,0],)"
        R"("normal":[0,0,-1],"up":[0,-1,0],"fov":100,"width":64,"height":64,"slab_mm":0,)"
        R"("slab_mode":"average","slab_samples":1,"window":400,"level":40,"link":true,)"
        R"("labels":{"left":"R","right":"L","top":"A","bottom":"P"},"cube":[1,0,0,0,1,0,0,0,1],)"
        R"("pixel_to_patient":{"top_left":[0,0,0],"step_x":[1,0,0],"step_y":[0,1,0]},)"
        R"("reference_lines":[]})";
    EXPECT_TRUE(decodeServerMessage(good));
    auto bad = [&](const std::string& from, const std::string& to) {
        std::string s = good;
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    EXPECT_SERVER_REFUSED(bad(R"("view_id":1)", R"("view_id":0)"), E::OutOfRange, "view_id");
    EXPECT_SERVER_REFUSED(bad(R"("left":"R")", R"("left":"<b>")"), E::BadValue, "labels.left");
    EXPECT_SERVER_REFUSED(bad(R"("cube":[1,0)", R"("cube":[2,0)"), E::OutOfRange, "cube[0]");
    std::string lines = R"("reference_lines":[)";
    for (std::size_t i = 0; i <= MAX_REFERENCE_LINES; ++i)
        lines += std::string(i ? "," : "") + R"({"view":"a","from":[0,0],"to":[1,1]})";
    EXPECT_SERVER_REFUSED(bad(R"("reference_lines":[])", lines + "]"), E::TooLarge,
                          "reference_lines");
    EXPECT_SERVER_REFUSED(
        R"({"type":"measurement","seq":1,"kind":"angle","points":[],"angle_degrees":181})",
        E::OutOfRange, "angle_degrees");
}

TEST(ViewServerMessages, DatasetOpenedPatientToWorldIsARotationsNumbers) {
    const std::string head =
        R"({"type":"dataset_opened","seq":1,"dataset":{"id":"a","dims":[1,1,1],"type":"uint8"})";
    const auto m = decodeServerMessage(head + R"(,"patient_to_world":[1,0,0,0,0,1,0,-1,0]})");
    ASSERT_TRUE(m);
    const auto& opened = std::get<DatasetOpened>(m->message);
    ASSERT_TRUE(opened.patientToWorld);
    EXPECT_EQ((*opened.patientToWorld)[5], 1.0);
    EXPECT_FALSE(std::get<DatasetOpened>(decodeServerMessage(head + "}")->message).patientToWorld);
    EXPECT_FALSE(decodeServerMessage(head + R"(,"patient_to_world":[1,0,0,0,1,0,0,0]})"));
    EXPECT_FALSE(decodeServerMessage(head + R"(,"patient_to_world":[2,0,0,0,1,0,0,0,1]})"));
    EXPECT_FALSE(decodeServerMessage(head + R"(,"patient_to_world":"I"})"));
}

}  // namespace
}  // namespace obscura::protocol
