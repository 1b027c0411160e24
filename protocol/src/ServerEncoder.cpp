// Encoding of server messages: the inverse of ServerDecoder.cpp.
#include "obscura/protocol/ServerCodec.h"

#include <type_traits>

#include "CommonCodec.h"
#include "JsonText.h"
#include "ViewCodec.h"

namespace obscura::protocol {
namespace {

using detail::enumName;
using nlohmann::json;

json encodeCapabilities(const Capabilities& c) {
    json encodings = json::array();
    for (Encoding e : c.encodings) encodings.push_back(enumName(e));
    return {{"methods", c.methods.is_array() ? c.methods : json::array()},
            {"encodings", std::move(encodings)},
            {"limits", detail::encodeLimits(c.limits)},
            {"features", c.features}};
}

void encodeBody(const Welcome& m, json& j) {
    j["protocol_version"] = m.protocolVersion;
    j["server"] = m.server;
    j["session_id"] = m.sessionId;
    j["auth_required"] = m.authRequired;
    j["capabilities"] = encodeCapabilities(m.capabilities);
}

void encodeBody(const AuthOk& m, json& j) {
    j["user"] = m.user;
}

void encodeBody(const Datasets& m, json& j) {
    json list = json::array();
    for (const DatasetInfo& d : m.datasets) list.push_back(detail::encodeDatasetInfo(d));
    j["datasets"] = std::move(list);
}

void encodeBody(const DatasetOpened& m, json& j) {
    j["dataset"] = detail::encodeDatasetInfo(m.dataset);
    if (!m.preset.empty()) j["preset"] = m.preset;
    if (m.patientToWorld) j["patient_to_world"] = *m.patientToWorld;
}

void encodeBody(const UploadAccepted& m, json& j) {
    j["upload_id"] = m.uploadId;
    j["max_chunk_bytes"] = m.maxChunkBytes;
}

void encodeBody(const UploadComplete& m, json& j) {
    j["upload_id"] = m.uploadId;
    j["dataset"] = detail::encodeDatasetInfo(m.dataset);
}

void encodeBody(const Progress& m, json& j) {
    j["task_id"] = m.taskId;
    j["fraction"] = m.fraction;
    j["message"] = m.message;
    if (m.frameId) j["frame_id"] = *m.frameId;
    if (m.samples) j["samples"] = *m.samples;
    if (m.standardError) j["standard_error"] = *m.standardError;
}

void encodeBody(const ErrorMessage& m, json& j) {
    j["code"] = std::string(toString(m.code));
    j["message"] = m.message;
    j["field"] = m.field;
}

void encodeBody(const PickResult& m, json& j) {
    j["hit"] = m.hit;
    if (!m.view.empty()) j["view"] = m.view;
    if (!m.hit) return;
    j["position"] = m.position;
    j["voxel"] = m.voxel;
    j["value"] = m.value;
}

void encodeBody(const Stats& m, json& j) {
    j["fps"] = m.fps;
    j["frames_rendered"] = m.framesRendered;
    j["frames_sent"] = m.framesSent;
    j["frames_dropped"] = m.framesDropped;
    j["bytes_sent"] = m.bytesSent;
    j["render_us"] = m.renderUs;
    j["encode_us"] = m.encodeUs;
    j["gpu_memory_bytes"] = m.gpuMemoryBytes;
    j["sessions"] = m.sessions;
    if (m.bricks)
        j["bricks"] = {{"resident_bytes", m.bricks->residentBytes},
                       {"streamed_total", m.bricks->streamedTotal},
                       {"streamed_per_second", m.bricks->streamedPerSecond},
                       {"hit_rate", m.bricks->hitRate},
                       {"cpu_cache_hit_rate", m.bricks->cpuCacheHitRate}};
    if (m.structures) {
        const StructureStats& x = *m.structures;
        json kinds = json::array();
        for (const StructureKindBytes& k : x.kinds)
            kinds.push_back({{"kind", k.kind}, {"resident_bytes", k.residentBytes}});
        j["structures"] = {{"budget_bytes", x.budgetBytes},
                           {"resident_bytes", x.residentBytes},
                           {"kinds", std::move(kinds)},
                           {"hits", x.hits},
                           {"misses", x.misses},
                           {"evictions", x.evictions}};
    }
    if (!m.session) return;
    const SessionStats& t = *m.session;
    j["session"] = {
        {"queue_wait_p50_us", t.queueWaitP50Us}, {"queue_wait_p95_us", t.queueWaitP95Us},
        {"render_p50_us", t.renderP50Us},        {"render_p95_us", t.renderP95Us},
        {"encode_p50_us", t.encodeP50Us},        {"encode_p95_us", t.encodeP95Us},
        {"latency_p50_us", t.latencyP50Us},      {"latency_p95_us", t.latencyP95Us},
        {"slice_p50_us", t.sliceP50Us},          {"slice_p95_us", t.sliceP95Us},
        {"slice_max_us", t.sliceMaxUs},          {"frames_rendered", t.framesRendered},
        {"frames_dropped", t.framesDropped},     {"render_seconds", t.renderSeconds}};
    if (!t.link) return;
    const LinkStats& l = *t.link;
    j["session"]["link"] = {{"rtt_ms", l.rttMs},
                            {"rtt_min_ms", l.rttMinMs},
                            {"delivery_kbps", l.deliveryKbps},
                            {"latency_estimate_ms", l.latencyEstimateMs},
                            {"target_latency_ms", l.targetLatencyMs},
                            {"level", l.level},
                            {"scale_factor", l.scaleFactor},
                            {"jpeg_quality", l.jpegQuality},
                            {"video_kbps", l.videoKbps},
                            {"changes", l.changes},
                            {"client_held_ms", l.clientHeldMs}};
}

void encodeBody(const SessionJoined& m, json& j) {
    j["session_id"] = m.sessionId;
    j["role"] = enumName(m.role);
    j["viewers"] = m.viewers;
}

void encodeBody(const ShareCreated& m, json& j) {
    j["share_token"] = m.shareToken;
}

void encodeBody(const ShareRevoked& m, json& j) {
    j["share_token"] = m.shareToken;
    j["viewers_closed"] = m.viewersClosed;
}

void encodeBody(const ViewerEvent& m, json& j) {
    j["event"] = enumName(m.event);
    j["viewers"] = m.viewers;
}

void encodeBody(const MeshAdded& m, json& j) {
    j["name"] = m.name;
    j["triangles"] = m.triangles;
}

void encodeBody(const Studies& m, json& j) {
    json studies = json::array();
    for (const PacsStudy& study : m.studies) {
        json series = json::array();
        for (const PacsSeries& x : study.series)
            series.push_back({{"series_uid", x.seriesUid},
                              {"modality", x.modality},
                              {"description", x.description},
                              {"instances", x.instances}});
        studies.push_back({{"study_uid", study.studyUid},
                           {"patient_name", study.patientName},
                           {"study_date", study.studyDate},
                           {"modality", study.modality},
                           {"series", std::move(series)}});
    }
    j["studies"] = std::move(studies);
}

void encodeBody(const Presets& m, json& j) {
    json presets = json::array();
    for (const TfPreset& p : m.presets) {
        json preset = {{"name", p.name}};
        if (!p.description.empty()) preset["description"] = p.description;
        if (!p.modality.empty()) preset["modality"] = p.modality;
        json tf = json::object();
        detail::encodeTransferFunction(p.domain, p.points, tf);
        preset["transfer_function"] = std::move(tf);
        presets.push_back(std::move(preset));
    }
    j["presets"] = std::move(presets);
}

void encodeBody(const ServerBye& m, json& j) {
    j["reason"] = m.reason;
}

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

}  // namespace

std::string encodeServerMessage(const ServerMessage& message) {
    return std::visit(
        [](const auto& m) {
            json j = json::object();
            j["type"] = std::decay_t<decltype(m)>::TYPE;
            if constexpr (requires { m.seq; }) {
                if constexpr (IsOptional<std::decay_t<decltype(m.seq)>>::value) {
                    if (m.seq) j["seq"] = *m.seq;
                } else {
                    j["seq"] = m.seq;
                }
            }
            encodeBody(m, j);
            return detail::dumpJson(j);
        },
        message);
}

}  // namespace obscura::protocol
