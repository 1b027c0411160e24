#include "CommonCodec.h"

#include <cmath>

#include <limits>

#include "obscura/protocol/ViewFields.h"

namespace obscura::protocol::detail {

nlohmann::json encodeDatasetInfo(const DatasetInfo& info) {
    nlohmann::json j = {
        {"id", info.id},          {"name", info.name},         {"dims", info.dims},
        {"type", info.voxelType}, {"modality", info.modality}, {"spacing", info.spacing}};
    if (info.valueRange) j["value_range"] = *info.valueRange;
    if (info.histogram)
        j["histogram"] = {{"bins", info.histogram->bins},
                          {"value_range", info.histogram->valueRange}};
    return j;
}

DatasetInfo decodeDatasetInfo(ObjectReader& r) {
    DatasetInfo info;
    info.id = r.string("id");
    info.name = r.string("name", true, "");
    const json& dims = readArray(r.require("dims"), r.path("dims"), 3, 3);
    for (std::size_t i = 0; i < 3; ++i)
        info.dims[i] = static_cast<std::uint32_t>(readUnsigned(
            dims[i], indexPath(r.path("dims"), i), 1, std::numeric_limits<std::uint32_t>::max()));
    info.voxelType = r.string("type");
    info.modality = r.string("modality", true, "");
    info.spacing = r.vec3("spacing", 0.0, MAX_COORDINATE, {1.0, 1.0, 1.0});
    for (std::size_t i = 0; i < 3; ++i)
        if (info.spacing[i] <= 0.0)
            fail(ErrorCode::OutOfRange, indexPath(r.path("spacing"), i), "must be positive");
    if (const json* range = r.find("value_range")) {
        const auto v =
            readNumbers<2>(*range, r.path("value_range"), -std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::max());
        if (v[0] > v[1])
            fail(ErrorCode::BadValue, r.path("value_range"), "min must not exceed max");
        info.valueRange = v;
    }
    if (const json* histogram = r.find("histogram")) {
        ObjectReader h = r.nested(*histogram, r.path("histogram"));
        DatasetHistogram out;
        const std::string binsPath = h.path("bins");
        const json& bins = readArray(h.require("bins"), binsPath, 1, MAX_HISTOGRAM_BINS);
        out.bins.reserve(bins.size());
        for (std::size_t i = 0; i < bins.size(); ++i)
            out.bins.push_back(readUnsigned(bins[i], indexPath(binsPath, i), 0,
                                            std::numeric_limits<std::uint64_t>::max()));
        out.valueRange =
            readNumbers<2>(h.require("value_range"), h.path("value_range"),
                           -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
        if (out.valueRange[0] > out.valueRange[1])
            fail(ErrorCode::BadValue, h.path("value_range"), "min must not exceed max");
        h.finish();
        info.histogram = std::move(out);
    }
    r.finish();
    return info;
}

void encodeTransferFunction(TfDomain domain, const std::vector<TfPoint>& points, json& out) {
    out["domain"] = std::string(toString(domain));
    json list = json::array();
    for (const TfPoint& p : points) list.push_back({{"value", p.value}, {"rgba", p.rgba}});
    out["points"] = std::move(list);
}

void decodeTransferFunction(ObjectReader& r, TfDomain& domain, std::vector<TfPoint>& points) {
    domain = r.enumeration("domain", TfDomain::Normalized);
    const double lo = domain == TfDomain::Normalized ? 0.0 : -std::numeric_limits<double>::max();
    const double hi = domain == TfDomain::Normalized ? 1.0 : std::numeric_limits<double>::max();
    const json& list = readArray(r.require("points"), r.path("points"), 1, r.limits().maxTfPoints);
    points.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
        ObjectReader p = r.nested(list[i], indexPath(r.path("points"), i));
        TfPoint point;
        point.value = p.number("value", lo, hi);
        point.rgba = readNumbers<4>(p.require("rgba"), p.path("rgba"), 0.0, 1.0);
        if (i > 0 && point.value < points.back().value)
            fail(ErrorCode::BadValue, p.path("value"), "values must not decrease");
        p.finish();
        points.push_back(point);
    }
}

nlohmann::json encodeLimits(const Limits& l) {
    return {{"max_message_bytes", l.maxMessageBytes},
            {"max_json_depth", l.maxJsonDepth},
            {"max_string_bytes", l.maxStringBytes},
            {"max_viewport", l.maxViewport},
            {"max_pixels", l.maxPixels},
            {"max_upload_bytes", l.maxUploadBytes},
            {"max_upload_chunk_bytes", l.maxUploadChunkBytes},
            {"max_volume_bytes", l.maxVolumeBytes},
            {"max_tf_points", l.maxTfPoints},
            {"max_input_rate", l.maxInputRate},
            {"max_input_burst", l.maxInputBurst},
            {"max_sessions", l.maxSessions},
            {"max_viewers_per_session", l.maxViewersPerSession},
            {"max_frames_in_flight", l.maxFramesInFlight},
            {"max_views", l.maxViews},
            {"idle_timeout_s", l.idleTimeoutSeconds}};
}

Limits decodeLimits(ObjectReader& r) {
    constexpr std::uint32_t U32 = std::numeric_limits<std::uint32_t>::max();
    // max_pixels * 4 must stay far from overflow; 2^40 pixels is absurd already.
    constexpr std::uint64_t MAX_PIXELS = 1ull << 40;
    Limits d;
    Limits l;
    l.maxMessageBytes = r.u32("max_message_bytes", 1, U32, d.maxMessageBytes);
    l.maxJsonDepth = r.u32("max_json_depth", 1, 1024, d.maxJsonDepth);
    l.maxStringBytes = r.u32("max_string_bytes", 1, U32, d.maxStringBytes);
    l.maxViewport = r.u32("max_viewport", 1, 1u << 20, d.maxViewport);
    l.maxPixels = r.unsignedInt("max_pixels", 1, MAX_PIXELS, d.maxPixels);
    l.maxUploadBytes = r.unsignedInt("max_upload_bytes", 0,
                                     std::numeric_limits<std::uint64_t>::max(), d.maxUploadBytes);
    l.maxUploadChunkBytes = r.u32("max_upload_chunk_bytes", 1, U32, d.maxUploadChunkBytes);
    l.maxVolumeBytes = r.unsignedInt("max_volume_bytes", 1,
                                     std::numeric_limits<std::uint64_t>::max(), d.maxVolumeBytes);
    l.maxTfPoints = r.u32("max_tf_points", 2, U32, d.maxTfPoints);
    l.maxInputRate = r.u32("max_input_rate", 1, U32, d.maxInputRate);
    l.maxInputBurst = r.u32("max_input_burst", 1, U32, d.maxInputBurst);
    l.maxSessions = r.u32("max_sessions", 1, U32, d.maxSessions);
    l.maxViewersPerSession = r.u32("max_viewers_per_session", 0, U32, d.maxViewersPerSession);
    l.maxFramesInFlight = r.u32("max_frames_in_flight", 1, U32, d.maxFramesInFlight);
    l.idleTimeoutSeconds = r.u32("idle_timeout_s", 0, U32, d.idleTimeoutSeconds);
    l.maxViews = r.u32("max_views", 0, MAX_VIEW_ID, d.maxViews);
    r.finish();
    return l;
}

double vectorLength(const Vec3& v) {
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

Vec3 crossProduct(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

void requireNonZero(const Vec3& v, const std::string& path) {
    if (vectorLength(v) < 1e-9) fail(ErrorCode::BadValue, path, "must not be the zero vector");
}

}  // namespace obscura::protocol::detail
