// Decoding of server messages (client side), following PROTOCOL.md "Server
// messages". Values a newer server may add to enumerations (encodings, error
// codes) are tolerated and reported as unknown fields, not refused: an older
// client must still understand the rest of a welcome.
#include "obscura/protocol/ServerCodec.h"

#include <limits>
#include <type_traits>

#include "CommonCodec.h"
#include "JsonReader.h"
#include "JsonText.h"
#include "MessageEnvelope.h"
#include "ViewCodec.h"
#include "obscura/protocol/DicomFields.h"

namespace obscura::protocol {
namespace {

using detail::fail;
using detail::indexPath;
using detail::json;
using detail::MAX_COORDINATE;
using detail::ObjectReader;

constexpr std::size_t MAX_LIST = 1u << 16;  // catalog entries, methods, features
constexpr double MAX_REAL = std::numeric_limits<double>::max();
constexpr std::uint64_t MAX_U64 = std::numeric_limits<std::uint64_t>::max();

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

DatasetInfo decodeDataset(ObjectReader& r, std::string_view key) {
    ObjectReader d = r.object(key);
    return detail::decodeDatasetInfo(d);
}

void decodeCapabilities(ObjectReader& r, Capabilities& c) {
    const json& methods = detail::readArray(r.require("methods"), r.path("methods"), 0, MAX_LIST);
    for (std::size_t i = 0; i < methods.size(); ++i) {
        const std::string path = indexPath(r.path("methods"), i);
        if (!methods[i].is_object()) fail(ErrorCode::BadValue, path, "must be an object");
        const auto name = methods[i].find("name");
        if (name == methods[i].end()) fail(ErrorCode::MissingField, path + ".name", "is required");
        detail::readString(*name, path + ".name", r.limits().maxStringBytes, false);
        const auto parameters = methods[i].find("parameters");
        if (parameters != methods[i].end() && !parameters->is_array())
            fail(ErrorCode::BadValue, path + ".parameters", "must be an array");
    }
    c.methods = methods;
    c.encodings.clear();
    if (const json* encodings = r.find("encodings")) {
        const json& list = detail::readArray(*encodings, r.path("encodings"), 0, MAX_LIST);
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string path = indexPath(r.path("encodings"), i);
            if (!list[i].is_string()) fail(ErrorCode::BadValue, path, "must be a string");
            if (auto e = enumFromString<Encoding>(list[i].get_ref<const std::string&>()))
                c.encodings.push_back(*e);
            else
                r.reportUnknown(path);
        }
    }
    if (r.has("limits")) {
        ObjectReader limits = r.object("limits");
        c.limits = detail::decodeLimits(limits);
    }
    c.features.clear();
    if (const json* features = r.find("features")) {
        const json& list = detail::readArray(*features, r.path("features"), 0, MAX_LIST);
        for (std::size_t i = 0; i < list.size(); ++i)
            c.features.push_back(detail::readString(list[i], indexPath(r.path("features"), i),
                                                    r.limits().maxStringBytes, false));
    }
    r.finish();
}

void decodeBody(ObjectReader& r, Welcome& m) {
    m.protocolVersion = r.u32("protocol_version", 1, 0xFFFF);
    m.server = r.string("server", true, "");
    m.sessionId = r.string("session_id");
    m.authRequired = r.boolean("auth_required", false);
    ObjectReader capabilities = r.object("capabilities");
    decodeCapabilities(capabilities, m.capabilities);
}

void decodeBody(ObjectReader& r, AuthOk& m) {
    m.user = r.string("user", true, "");
}

void decodeBody(ObjectReader& r, Datasets& m) {
    const json& list = detail::readArray(r.require("datasets"), "datasets", 0, MAX_LIST);
    for (std::size_t i = 0; i < list.size(); ++i) {
        ObjectReader d = r.nested(list[i], indexPath("datasets", i));
        m.datasets.push_back(detail::decodeDatasetInfo(d));
    }
}

void decodeBody(ObjectReader& r, DatasetOpened& m) {
    m.dataset = decodeDataset(r, "dataset");
    m.preset = r.string("preset", true, "");
    if (r.has("patient_to_world"))
        m.patientToWorld = detail::readNumbers<9>(r.require("patient_to_world"), "patient_to_world",
                                                  -1.0 - 1e-6, 1.0 + 1e-6);
}

void decodeBody(ObjectReader& r, UploadAccepted& m) {
    m.uploadId = r.u32("upload_id");
    m.maxChunkBytes = r.u32("max_chunk_bytes", 1);
}

void decodeBody(ObjectReader& r, UploadComplete& m) {
    m.uploadId = r.u32("upload_id");
    m.dataset = decodeDataset(r, "dataset");
}

void decodeBody(ObjectReader& r, Progress& m) {
    m.taskId = r.u32("task_id");
    m.fraction = r.number("fraction", 0.0, 1.0);
    m.message = r.string("message", true, "");
    if (r.has("frame_id")) m.frameId = r.u32("frame_id");
    if (r.has("samples"))
        m.samples = r.unsignedInt("samples", 0, std::numeric_limits<std::uint64_t>::max());
    if (r.has("standard_error"))
        m.standardError = r.number("standard_error", 0.0, std::numeric_limits<double>::max());
}

void decodeBody(ObjectReader& r, ErrorMessage& m) {
    const std::string code = r.string("code");
    if (auto known = errorCodeFromString(code)) {
        m.code = *known;
    } else {
        // Codes are only ever added; an unknown one is a server-side failure
        // as far as this client can tell.
        m.code = ErrorCode::Internal;
        r.reportUnknown("code");
    }
    m.message = r.string("message", true, "");
    m.field = r.string("field", true, "");
}

void decodeBody(ObjectReader& r, PickResult& m) {
    m.hit = r.boolean("hit");
    if (r.has("view")) m.view = viewNameField(r, "view");
    if (!m.hit) return;
    m.position = r.vec3("position", -MAX_REAL, MAX_REAL);
    const json& voxel = detail::readArray(r.require("voxel"), "voxel", 3, 3);
    for (std::size_t i = 0; i < 3; ++i)
        m.voxel[i] = static_cast<std::uint32_t>(
            detail::readUnsigned(voxel[i], indexPath("voxel", i), 0, 0xFFFFFFFFu));
    m.value = r.number("value", -MAX_REAL, MAX_REAL);
}

void decodeStructureStats(ObjectReader& r, StructureStats& x) {
    ObjectReader s = r.object("structures");
    x.budgetBytes = s.unsignedInt("budget_bytes", 0, MAX_U64, 0);
    x.residentBytes = s.unsignedInt("resident_bytes", 0, MAX_U64, 0);
    x.hits = s.unsignedInt("hits", 0, MAX_U64, 0);
    x.misses = s.unsignedInt("misses", 0, MAX_U64, 0);
    x.evictions = s.unsignedInt("evictions", 0, MAX_U64, 0);
    if (!s.has("kinds")) return;
    const std::string path = s.path("kinds");
    const json& kinds = detail::readArray(s.require("kinds"), path, 0, MAX_STRUCTURE_KINDS);
    for (std::size_t i = 0; i < kinds.size(); ++i) {
        ObjectReader k = s.nested(kinds[i], indexPath(path, i));
        x.kinds.push_back({k.string("kind"), k.unsignedInt("resident_bytes", 0, MAX_U64, 0)});
        k.finish();
    }
}

void decodeBody(ObjectReader& r, Stats& m) {
    m.fps = r.number("fps", 0.0, 1e9, 0.0);
    m.framesRendered = r.unsignedInt("frames_rendered", 0, MAX_U64, 0);
    m.framesSent = r.unsignedInt("frames_sent", 0, MAX_U64, 0);
    m.framesDropped = r.unsignedInt("frames_dropped", 0, MAX_U64, 0);
    m.bytesSent = r.unsignedInt("bytes_sent", 0, MAX_U64, 0);
    m.renderUs = r.u32("render_us", 0, 0xFFFFFFFFu, 0);
    m.encodeUs = r.u32("encode_us", 0, 0xFFFFFFFFu, 0);
    m.gpuMemoryBytes = r.unsignedInt("gpu_memory_bytes", 0, MAX_U64, 0);
    m.sessions = r.u32("sessions", 0, 0xFFFFFFFFu, 0);
    if (r.has("bricks")) {
        ObjectReader b = r.object("bricks");
        BrickStats& x = m.bricks.emplace();
        x.residentBytes = b.unsignedInt("resident_bytes", 0, MAX_U64, 0);
        x.streamedTotal = b.unsignedInt("streamed_total", 0, MAX_U64, 0);
        x.streamedPerSecond = b.number("streamed_per_second", 0.0, 1e12, 0.0);
        x.hitRate = b.number("hit_rate", 0.0, 1.0, 0.0);
        x.cpuCacheHitRate = b.number("cpu_cache_hit_rate", 0.0, 1.0, 0.0);
    }
    if (r.has("structures")) decodeStructureStats(r, m.structures.emplace());
    if (r.has("session")) {
        ObjectReader s = r.object("session");
        SessionStats& t = m.session.emplace();
        const auto us = [&](std::string_view key) { return s.u32(key, 0, 0xFFFFFFFFu, 0); };
        t.queueWaitP50Us = us("queue_wait_p50_us");
        t.queueWaitP95Us = us("queue_wait_p95_us");
        t.renderP50Us = us("render_p50_us");
        t.renderP95Us = us("render_p95_us");
        t.encodeP50Us = us("encode_p50_us");
        t.encodeP95Us = us("encode_p95_us");
        t.latencyP50Us = us("latency_p50_us");
        t.latencyP95Us = us("latency_p95_us");
        t.sliceP50Us = us("slice_p50_us");
        t.sliceP95Us = us("slice_p95_us");
        t.sliceMaxUs = us("slice_max_us");
        t.framesRendered = s.unsignedInt("frames_rendered", 0, MAX_U64, 0);
        t.framesDropped = s.unsignedInt("frames_dropped", 0, MAX_U64, 0);
        t.renderSeconds = s.number("render_seconds", 0.0, 1e12, 0.0);
        if (s.has("link")) {
            ObjectReader k = s.object("link");
            LinkStats& l = t.link.emplace();
            l.rttMs = k.number("rtt_ms", 0.0, 1e9, 0.0);
            l.rttMinMs = k.number("rtt_min_ms", 0.0, 1e9, 0.0);
            l.deliveryKbps = k.number("delivery_kbps", 0.0, 1e12, 0.0);
            l.latencyEstimateMs = k.number("latency_estimate_ms", 0.0, 1e9, 0.0);
            l.targetLatencyMs = k.number("target_latency_ms", 0.0, 1e9, 0.0);
            l.level = k.u32("level", 0, 1000, 0);
            l.scaleFactor = k.number("scale_factor", 0.0, 1.0, 1.0);
            l.jpegQuality = k.u32("jpeg_quality", 0, 100, 0);
            l.videoKbps = k.u32("video_kbps", 0, 0xFFFFFFFFu, 0);
            l.changes = k.unsignedInt("changes", 0, MAX_U64, 0);
            l.clientHeldMs = k.number("client_held_ms", 0.0, 1e9, 0.0);
        }
    }
}

void decodeBody(ObjectReader& r, SessionJoined& m) {
    m.sessionId = r.string("session_id");
    m.role = r.enumeration("role", SessionRole::Viewer);
    m.viewers = r.u32("viewers", 0, 0xFFFFFFFFu, 0);
}

void decodeBody(ObjectReader& r, ShareCreated& m) {
    m.shareToken = r.string("share_token");
}

void decodeBody(ObjectReader& r, ShareRevoked& m) {
    m.shareToken = r.string("share_token");
    m.viewersClosed = r.u32("viewers_closed", 0, 0xFFFFFFFFu, 0);
}

void decodeBody(ObjectReader& r, ViewerEvent& m) {
    m.event = r.enumeration<ViewerChange>("event");
    m.viewers = r.u32("viewers", 0, 0xFFFFFFFFu, 0);
}

void decodeBody(ObjectReader& r, MeshAdded& m) {
    m.name = r.string("name");
    m.triangles = r.unsignedInt("triangles", 0, MAX_U64);
}

std::string uidMember(ObjectReader& r, std::string_view key) {
    std::string uid = r.string(key);
    if (!isDicomUid(uid)) fail(ErrorCode::BadValue, r.path(key), "must be a DICOM UID");
    return uid;
}

void decodeBody(ObjectReader& r, Studies& m) {
    const json& studies = detail::readArray(r.require("studies"), "studies", 0, MAX_PACS_STUDIES);
    for (std::size_t i = 0; i < studies.size(); ++i) {
        ObjectReader s = r.nested(studies[i], indexPath("studies", i));
        PacsStudy study;
        study.studyUid = uidMember(s, "study_uid");
        study.patientName = s.string("patient_name", true);
        study.studyDate = s.string("study_date", true);
        study.modality = s.string("modality", true);
        const json& series =
            detail::readArray(s.require("series"), s.path("series"), 0, MAX_PACS_SERIES);
        for (std::size_t k = 0; k < series.size(); ++k) {
            ObjectReader x = s.nested(series[k], indexPath(s.path("series"), k));
            PacsSeries item;
            item.seriesUid = uidMember(x, "series_uid");
            item.modality = x.string("modality", true);
            item.description = x.string("description", true);
            item.instances = x.u32("instances");
            x.finish();
            study.series.push_back(std::move(item));
        }
        s.finish();
        m.studies.push_back(std::move(study));
    }
}

void decodeBody(ObjectReader& r, Presets& m) {
    const json& presets = detail::readArray(r.require("presets"), "presets", 0, MAX_PRESETS);
    for (std::size_t i = 0; i < presets.size(); ++i) {
        ObjectReader p = r.nested(presets[i], indexPath("presets", i));
        TfPreset preset;
        preset.name = p.string("name");
        preset.description = p.string("description", true, "");
        preset.modality = p.string("modality", true, "");
        ObjectReader tf = p.object("transfer_function");
        detail::decodeTransferFunction(tf, preset.domain, preset.points);
        tf.finish();
        p.finish();
        m.presets.push_back(std::move(preset));
    }
}

void decodeBody(ObjectReader& r, ServerBye& m) {
    m.reason = r.string("reason", true, "");
}

template <typename T>
void decodeSeq(ObjectReader& r, T& message) {
    if constexpr (requires { message.seq; }) {
        if constexpr (IsOptional<decltype(message.seq)>::value) {
            if (r.has("seq"))
                message.seq = r.u32("seq");
            else
                r.find("seq");
        } else {
            message.seq = r.u32("seq");
        }
    }
}

}  // namespace

Expected<Decoded<ServerMessage>> decodeServerMessage(std::string_view text, const Limits& limits) {
    return detail::decodeEnvelope<ServerMessage>(text, limits, [](ObjectReader& r, auto& message) {
        decodeSeq(r, message);
        decodeBody(r, message);
    });
}

std::vector<std::string_view> serverMessageTypes() {
    return detail::messageTypeNames<ServerMessage>();
}

ErrorMessage toErrorMessage(const DecodeError& error) {
    const DecodeError clipped = clippedForEcho(error);
    return ErrorMessage{clipped.seq, clipped.code, clipped.message, clipped.field};
}

}  // namespace obscura::protocol
