// Slice views and measurements on the wire (PROTOCOL.md "Slice views"):
// every field bounded on the way in, in both directions.
#include "ViewCodec.h"

#include <cmath>
#include <limits>

#include "CommonCodec.h"
#include "obscura/protocol/ViewFields.h"

namespace obscura::protocol {
namespace {

using detail::crossProduct;
using detail::fail;
using detail::indexPath;
using detail::json;
using detail::MAX_COORDINATE;
using detail::ObjectReader;
using detail::vectorLength;

constexpr double MAX_REAL = std::numeric_limits<double>::max();
constexpr std::uint64_t MAX_U64 = std::numeric_limits<std::uint64_t>::max();

// A direction: finite, within MAX_COORDINATE, not the zero vector.
Vec3 direction(ObjectReader& r, std::string_view key) {
    const Vec3 v = r.vec3(key, -MAX_COORDINATE, MAX_COORDINATE);
    detail::requireNonZero(v, r.path(key));
    return v;
}

// Printable ASCII: the id is echoed into the client's list.
bool isPrintable(const std::string& s) {
    for (const unsigned char c : s)
        if (c < 0x20 || c > 0x7E) return false;
    return true;
}

MeasurePoint decodePoint(ObjectReader& r, const json& value, const std::string& path) {
    if (value.is_array())
        return detail::readNumbers<3>(value, path, -MAX_COORDINATE, MAX_COORDINATE);
    if (!value.is_object())
        fail(ErrorCode::BadValue, path, "must be [x, y, z] (mm) or {view, x, y} (pixels)");
    ObjectReader p = r.nested(value, path);
    ViewPixel pixel;
    pixel.view = viewNameField(p, "view");
    const double max = r.limits().maxViewport;
    pixel.x = p.number("x", 0.0, max);
    pixel.y = p.number("y", 0.0, max);
    p.finish();
    return pixel;
}

std::size_t pointCount(MeasureKind kind) {
    switch (kind) {
        case MeasureKind::Distance:
            return 2;
        case MeasureKind::Angle:
            return 3;
        case MeasureKind::Value:
            return 1;
        default:
            return 0;
    }
}

// A region given by the measure's two points: only its shape and, for a
// box, its depth along the view's normal (the server resolves the rest).
MeasureRegion decodeRegionFromPoints(ObjectReader& r) {
    MeasureRegion region;
    region.shape = r.enumeration<RegionShape>("shape");
    region.fromPoints = true;
    // Geometry twice would be ambiguous: the points win only when alone.
    for (const char* key : {"center", "radius", "half_size", "axes"})
        if (r.has(key)) fail(ErrorCode::BadValue, r.path(key), "not with two points");
    if (r.has("depth_mm")) {
        if (region.shape != RegionShape::Box)
            fail(ErrorCode::BadValue, r.path("depth_mm"), "is for a box");
        region.depthMm = r.number("depth_mm", 0.0, MAX_REGION_MM);
    }
    return region;
}

MeasureRegion decodeRegion(ObjectReader& r, bool fromPoints) {
    if (fromPoints) return decodeRegionFromPoints(r);
    MeasureRegion region;
    region.shape = r.enumeration<RegionShape>("shape");
    region.center = r.vec3("center", -MAX_COORDINATE, MAX_COORDINATE);
    if (region.shape == RegionShape::Sphere) {
        region.radius = r.number("radius", 0.0, MAX_REGION_MM);
        if (region.radius <= 0.0) fail(ErrorCode::OutOfRange, r.path("radius"), "must be positive");
        return region;
    }
    region.halfSize = r.vec3("half_size", 0.0, MAX_REGION_MM);
    if (const json* axes = r.find("axes")) {
        const json& list = detail::readArray(*axes, r.path("axes"), 3, 3);
        std::array<Vec3, 3> a{};
        for (std::size_t i = 0; i < 3; ++i) {
            const std::string path = indexPath(r.path("axes"), i);
            a[i] = detail::readNumbers<3>(list[i], path, -MAX_COORDINATE, MAX_COORDINATE);
            detail::requireNonZero(a[i], path);
        }
        const double volume = std::abs(a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]));
        if (volume < 1e-6 * vectorLength(a[0]) * vectorLength(a[1]) * vectorLength(a[2]))
            fail(ErrorCode::BadValue, r.path("axes"), "must be linearly independent");
        region.axes = a;
    }
    return region;
}

json encodePoint(const MeasurePoint& p) {
    if (const auto* v = std::get_if<Vec3>(&p)) return *v;
    const auto& px = std::get<ViewPixel>(p);
    return {{"view", px.view}, {"x", px.x}, {"y", px.y}};
}

std::array<double, 2> pixelPair(ObjectReader& r, std::string_view key) {
    const json& a = detail::readArray(r.require(key), r.path(key), 2, 2);
    return {detail::readNumber(a[0], indexPath(r.path(key), 0), -MAX_REAL, MAX_REAL),
            detail::readNumber(a[1], indexPath(r.path(key), 1), -MAX_REAL, MAX_REAL)};
}

std::string labelField(const json& value, const std::string& path) {
    std::string s = detail::readString(value, path, 8, true);
    for (const char c : s)
        if (std::string_view("LRAPSI").find(c) == std::string_view::npos)
            fail(ErrorCode::BadValue, path, "must be letters of L R A P S I");
    return s;
}

}  // namespace

std::string viewNameField(ObjectReader& r, std::string_view key) {
    std::string name = r.string(key);
    if (!isViewName(name)) fail(ErrorCode::BadValue, r.path(key), "must be 1-32 of a-z 0-9 _ -");
    return name;
}

// --- client messages --------------------------------------------------------

void decodeBody(ObjectReader& r, SetView& m) {
    m.view = viewNameField(r, "view");
    if (m.view == "3d")
        fail(ErrorCode::BadValue, "view", "\"3d\" is the 3D view: set_camera moves it");
    m.kind = r.enumeration<SliceKind>("kind");
    if (r.has("center")) m.center = r.vec3("center", -MAX_COORDINATE, MAX_COORDINATE);
    if (r.has("normal")) m.normal = direction(r, "normal");
    if (r.has("up")) m.up = direction(r, "up");
    if (m.normal && m.up &&
        vectorLength(crossProduct(*m.normal, *m.up)) <
            1e-6 * vectorLength(*m.normal) * vectorLength(*m.up))
        fail(ErrorCode::BadValue, "up", "must not be parallel to normal");
    if (r.has("fov")) {
        m.fov = r.number("fov", 0.0, MAX_FOV_MM);
        if (*m.fov <= 0.0) fail(ErrorCode::OutOfRange, "fov", "must be positive");
    }
    m.slabMm = r.number("slab_mm", 0.0, MAX_SLAB_MM, 0.0);
    m.slabMode = r.enumeration("slab_mode", SlabMode::Average);
    if (r.has("window")) {
        m.window = r.number("window", 0.0, MAX_WINDOW);
        if (*m.window <= 0.0) fail(ErrorCode::OutOfRange, "window", "must be positive");
    }
    if (r.has("level")) m.level = r.number("level", -MAX_WINDOW, MAX_WINDOW);
    m.interpolation = r.enumeration("interpolation", Interpolation::Trilinear);
    m.width = r.u32("width", 1, r.limits().maxViewport, 256);
    m.height = r.u32("height", 1, r.limits().maxViewport, 256);
    if (std::uint64_t{m.width} * m.height > r.limits().maxPixels)
        fail(ErrorCode::TooLarge, "width",
             "width*height exceeds " + std::to_string(r.limits().maxPixels) + " pixels");
    m.link = r.boolean("link", true);
}

void decodeBody(ObjectReader& r, RemoveView& m) {
    m.view = viewNameField(r, "view");
}

void decodeBody(ObjectReader& r, Measure& m) {
    m.kind = r.enumeration<MeasureKind>("kind");
    const std::size_t want = pointCount(m.kind);
    const json* points = r.find("points");
    if (want > 0 && !points) fail(ErrorCode::MissingField, "points", "is required");
    if (points) {
        // A region takes none (its `region` says all) or two (centre and rim,
        // or opposite box corners).
        const bool region = m.kind == MeasureKind::Region;
        const json& list = detail::readArray(*points, "points", want, region ? 2 : want);
        if (region && list.size() == 1)
            fail(ErrorCode::BadValue, "points", "a region takes 0 or 2 points");
        for (std::size_t i = 0; i < list.size(); ++i)
            m.points.push_back(decodePoint(r, list[i], indexPath("points", i)));
    }
    if (m.kind == MeasureKind::Region) {
        ObjectReader region = r.object("region");
        m.region = decodeRegion(region, m.points.size() == 2);
        region.finish();
    } else if (r.has("region")) {
        fail(ErrorCode::BadValue, "region", "is only for kind region");
    }
    m.interpolation = r.enumeration("interpolation", Interpolation::Trilinear);
    m.id = r.string("id", true, "");
    if (m.id.size() > MAX_MEASURE_ID_CHARS || !isPrintable(m.id))
        fail(ErrorCode::BadValue, "id", "must be at most 64 printable ASCII characters");
}

void encodeBody(const SetView& m, json& j) {
    j["view"] = m.view;
    j["kind"] = detail::enumName(m.kind);
    if (m.center) j["center"] = *m.center;
    if (m.normal) j["normal"] = *m.normal;
    if (m.up) j["up"] = *m.up;
    if (m.fov) j["fov"] = *m.fov;
    j["slab_mm"] = m.slabMm;
    j["slab_mode"] = detail::enumName(m.slabMode);
    if (m.window) j["window"] = *m.window;
    if (m.level) j["level"] = *m.level;
    j["interpolation"] = detail::enumName(m.interpolation);
    j["width"] = m.width;
    j["height"] = m.height;
    j["link"] = m.link;
}

void encodeBody(const RemoveView& m, json& j) {
    j["view"] = m.view;
}

void encodeBody(const Measure& m, json& j) {
    j["kind"] = detail::enumName(m.kind);
    if (!m.points.empty()) {
        json points = json::array();
        for (const MeasurePoint& p : m.points) points.push_back(encodePoint(p));
        j["points"] = std::move(points);
    }
    if (m.region) {
        const MeasureRegion& g = *m.region;
        json region = {{"shape", detail::enumName(g.shape)}};
        if (g.fromPoints) {
            if (g.depthMm) region["depth_mm"] = *g.depthMm;
        } else if (g.shape == RegionShape::Sphere) {
            region["center"] = g.center;
            region["radius"] = g.radius;
        } else {
            region["center"] = g.center;
            region["half_size"] = g.halfSize;
            if (g.axes) region["axes"] = *g.axes;
        }
        j["region"] = std::move(region);
    }
    j["interpolation"] = detail::enumName(m.interpolation);
    j["id"] = m.id;
}

// --- server messages --------------------------------------------------------

void decodeBody(ObjectReader& r, ViewStateMessage& m) {
    m.view = viewNameField(r, "view");
    m.viewId = r.u32("view_id", 1, MAX_VIEW_ID);
    m.kind = r.enumeration<SliceKind>("kind");
    m.center = r.vec3("center", -MAX_REAL, MAX_REAL);
    m.normal = r.vec3("normal", -MAX_REAL, MAX_REAL);
    m.up = r.vec3("up", -MAX_REAL, MAX_REAL);
    m.fov = r.number("fov", 0.0, MAX_REAL);
    m.width = r.u32("width", 1, r.limits().maxViewport);
    m.height = r.u32("height", 1, r.limits().maxViewport);
    m.slabMm = r.number("slab_mm", 0.0, MAX_REAL);
    m.slabMode = r.enumeration<SlabMode>("slab_mode");
    m.slabSamples = r.u32("slab_samples", 1);
    m.window = r.number("window", 0.0, MAX_REAL);
    m.level = r.number("level", -MAX_REAL, MAX_REAL);
    m.link = r.boolean("link");
    ObjectReader labels = r.object("labels");
    const char* edges[] = {"left", "right", "top", "bottom"};
    for (std::size_t i = 0; i < 4; ++i)
        m.labels[i] = labelField(labels.require(edges[i]), labels.path(edges[i]));
    labels.finish();
    m.cube = detail::readNumbers<9>(r.require("cube"), "cube", -1.0 - 1e-6, 1.0 + 1e-6);
    ObjectReader map = r.object("pixel_to_patient");
    m.topLeft = map.vec3("top_left", -MAX_REAL, MAX_REAL);
    m.stepX = map.vec3("step_x", -MAX_REAL, MAX_REAL);
    m.stepY = map.vec3("step_y", -MAX_REAL, MAX_REAL);
    map.finish();
    const json& lines =
        detail::readArray(r.require("reference_lines"), "reference_lines", 0, MAX_REFERENCE_LINES);
    for (std::size_t i = 0; i < lines.size(); ++i) {
        ObjectReader l = r.nested(lines[i], indexPath("reference_lines", i));
        ReferenceLine line;
        line.view = viewNameField(l, "view");
        line.from = pixelPair(l, "from");
        line.to = pixelPair(l, "to");
        l.finish();
        m.referenceLines.push_back(std::move(line));
    }
}

void decodeBody(ObjectReader& r, ViewRemoved& m) {
    m.view = viewNameField(r, "view");
}

void decodeBody(ObjectReader& r, Measurement& m) {
    m.id = r.string("id", true, "");
    if (m.id.size() > MAX_MEASURE_ID_CHARS || !isPrintable(m.id))
        fail(ErrorCode::BadValue, "id", "must be at most 64 printable ASCII characters");
    m.kind = r.enumeration<MeasureKind>("kind");
    const json& points = detail::readArray(r.require("points"), "points", 0, 3);
    for (std::size_t i = 0; i < points.size(); ++i)
        m.points.push_back(
            detail::readNumbers<3>(points[i], indexPath("points", i), -MAX_REAL, MAX_REAL));
    const auto number = [&](std::string_view key, double min, std::optional<double>& out) {
        if (r.has(key)) out = r.number(key, min, MAX_REAL);
    };
    number("distance_mm", 0.0, m.distanceMm);
    number("angle_degrees", 0.0, m.angleDegrees);
    if (m.angleDegrees && *m.angleDegrees > 180.0)
        fail(ErrorCode::OutOfRange, "angle_degrees", "must be in [0, 180]");
    number("value", -MAX_REAL, m.value);
    if (r.has("voxel")) {
        const json& v = detail::readArray(r.require("voxel"), "voxel", 3, 3);
        std::array<std::uint32_t, 3> voxel{};
        for (std::size_t i = 0; i < 3; ++i)
            voxel[i] = static_cast<std::uint32_t>(
                detail::readUnsigned(v[i], indexPath("voxel", i), 0, 0xFFFFFFFFu));
        m.voxel = voxel;
    }
    if (r.has("index")) m.index = r.vec3("index", -MAX_REAL, MAX_REAL);
    if (r.has("count")) m.count = r.unsignedInt("count", 0, MAX_U64);
    if (r.has("non_finite")) m.nonFinite = r.unsignedInt("non_finite", 0, MAX_U64);
    number("mean", -MAX_REAL, m.mean);
    number("min", -MAX_REAL, m.min);
    number("max", -MAX_REAL, m.max);
    number("stddev", 0.0, m.stddev);
    number("volume_mm3", 0.0, m.volumeMm3);
    m.unit = r.string("unit", true, "");
    if (m.unit.size() > 16 || !isPrintable(m.unit))
        fail(ErrorCode::BadValue, "unit", "must be at most 16 printable ASCII characters");
}

void encodeBody(const ViewStateMessage& m, json& j) {
    j["view"] = m.view;
    j["view_id"] = m.viewId;
    j["kind"] = detail::enumName(m.kind);
    j["center"] = m.center;
    j["normal"] = m.normal;
    j["up"] = m.up;
    j["fov"] = m.fov;
    j["width"] = m.width;
    j["height"] = m.height;
    j["slab_mm"] = m.slabMm;
    j["slab_mode"] = detail::enumName(m.slabMode);
    j["slab_samples"] = m.slabSamples;
    j["window"] = m.window;
    j["level"] = m.level;
    j["link"] = m.link;
    j["labels"] = {{"left", m.labels[0]},
                   {"right", m.labels[1]},
                   {"top", m.labels[2]},
                   {"bottom", m.labels[3]}};
    j["cube"] = m.cube;
    j["pixel_to_patient"] = {{"top_left", m.topLeft}, {"step_x", m.stepX}, {"step_y", m.stepY}};
    json lines = json::array();
    for (const ReferenceLine& l : m.referenceLines)
        lines.push_back({{"view", l.view}, {"from", l.from}, {"to", l.to}});
    j["reference_lines"] = std::move(lines);
}

void encodeBody(const ViewRemoved& m, json& j) {
    j["view"] = m.view;
}

void encodeBody(const Measurement& m, json& j) {
    j["id"] = m.id;
    j["kind"] = detail::enumName(m.kind);
    j["points"] = m.points;
    const auto put = [&](const char* key, const auto& v) {
        if (v) j[key] = *v;
    };
    put("distance_mm", m.distanceMm);
    put("angle_degrees", m.angleDegrees);
    put("value", m.value);
    put("voxel", m.voxel);
    put("index", m.index);
    put("count", m.count);
    put("non_finite", m.nonFinite);
    put("mean", m.mean);
    put("min", m.min);
    put("max", m.max);
    put("stddev", m.stddev);
    put("volume_mm3", m.volumeMm3);
    j["unit"] = m.unit;
}

}  // namespace obscura::protocol
