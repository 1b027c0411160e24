// Encoding of client messages: the inverse of ClientDecoder.cpp. Fields at
// their defaults are still written, so a message means the same to a peer
// with other defaults.
#include "obscura/protocol/ClientCodec.h"

#include "CommonCodec.h"
#include "JsonText.h"
#include "ViewCodec.h"
#include "obscura/protocol/Base64.h"

namespace obscura::protocol {
namespace {

using detail::enumName;
using nlohmann::json;

void encodeBody(const Hello& m, json& j) {
    j["protocol_version"] = m.protocolVersion;
    j["min_protocol_version"] = m.minProtocolVersion;
    j["client"] = m.client;
    if (!m.capabilities.empty()) j["capabilities"] = m.capabilities;
    if (!m.encodings.empty()) {
        json encodings = json::array();
        for (Encoding e : m.encodings) encodings.push_back(enumName(e));
        j["encodings"] = std::move(encodings);
    }
}

void encodeBody(const Auth& m, json& j) {
    j["token"] = m.token;
}
void encodeBody(const ListDatasets&, json&) {}
void encodeBody(const OpenDataset& m, json& j) {
    j["dataset_id"] = m.datasetId;
    if (!m.labels.empty()) j["labels"] = m.labels;
}

void encodeBody(const UploadBegin& m, json& j) {
    j["name"] = m.name;
    j["file_name"] = m.fileName;
    j["total_size"] = m.totalSize;
    j["sha256"] = m.sha256;
}

void encodeBody(const UploadChunk& m, json& j) {
    j["upload_id"] = m.uploadId;
    j["offset"] = m.offset;
    j["data"] = base64Encode(m.data);
}

void encodeBody(const UploadEnd& m, json& j) {
    j["upload_id"] = m.uploadId;
}

void encodeBody(const SetCamera& m, json& j) {
    if (const auto* look = std::get_if<LookAt>(&m.pose)) {
        j["eye"] = look->eye;
        j["target"] = look->target;
        j["up"] = look->up;
    } else {
        const auto& orbit = std::get<Orbit>(m.pose);
        j["orbit"] = {{"azimuth", orbit.azimuth},
                      {"elevation", orbit.elevation},
                      {"distance", orbit.distance},
                      {"target", orbit.target}};
    }
    j["projection"] = enumName(m.projection);
    j["fov"] = m.fov;
}

void encodeBody(const SetLight& m, json& j) {
    j["kind"] = enumName(m.kind);
    j["space"] = enumName(m.space);
    if (m.kind == LightKind::Directional)
        j["direction"] = m.direction;
    else
        j["position"] = m.position;
    j["color"] = m.color;
    j["intensity"] = m.intensity;
}

void encodeBody(const SetTransferFunction& m, json& j) {
    detail::encodeTransferFunction(m.domain, m.points, j);
}

void encodeBody(const SetMethod& m, json& j) {
    j["name"] = m.name;
    j["parameters"] = m.parameters.is_object() ? m.parameters : json::object();
}

void encodeBody(const SetViewport& m, json& j) {
    j["width"] = m.width;
    j["height"] = m.height;
}

void encodeBody(const SetQuality& m, json& j) {
    j["interactive_scale"] = m.interactiveScale;
    j["still_quality"] = m.stillQuality;
    j["encoding"] = enumName(m.encoding);
    j["jpeg_quality"] = m.jpegQuality;
    j["still_passes"] = m.stillPasses;
}

void encodeBody(const RequestStill&, json&) {}
void encodeBody(const Screenshot& m, json& j) {
    if (m.annotate) j["annotate"] = true;
}

void encodeBody(const SetOverlays& m, json& j) {
    j["slice_planes"] = m.slicePlanes;
}
void encodeBody(const GetStats&, json&) {}

void encodeBody(const Pick& m, json& j) {
    j["x"] = m.x;
    j["y"] = m.y;
    if (!m.view.empty()) j["view"] = m.view;
}

void encodeBody(const FrameAck& m, json& j) {
    j["frame_id"] = m.frameId;
    if (m.viewId != 0) j["view_id"] = m.viewId;
    if (m.heldMs > 0.0) j["held_ms"] = m.heldMs;
}

void encodeBody(const JoinSession& m, json& j) {
    j["share_token"] = m.shareToken;
    j["role"] = enumName(m.role);
}

void encodeBody(const CancelTask& m, json& j) {
    j["task_id"] = m.taskId;
}
void encodeBody(const AddMesh& m, json& j) {
    j["name"] = m.name;
    j["source"] = m.source;
    j["transform"] = m.transform;
    j["color"] = m.color;
    j["opacity"] = m.opacity;
}

void encodeBody(const RemoveMesh& m, json& j) {
    j["name"] = m.name;
}

void encodeBody(const CreateShare&, json&) {}

void encodeBody(const RevokeShare& m, json& j) {
    j["share_token"] = m.shareToken;
}

void encodeBody(const SearchStudies& m, json& j) {
    j["pacs"] = m.pacs;
    // Only the filters the client set: an empty one matches everything.
    if (!m.patientName.empty()) j["patient_name"] = m.patientName;
    if (!m.patientId.empty()) j["patient_id"] = m.patientId;
    if (!m.modality.empty()) j["modality"] = m.modality;
    if (!m.studyDate.empty()) j["study_date"] = m.studyDate;
}

void encodeBody(const OpenSeries& m, json& j) {
    j["pacs"] = m.pacs;
    j["study_uid"] = m.studyUid;
    j["series_uid"] = m.seriesUid;
}

void encodeBody(const ListPresets&, json&) {}
void encodeBody(const RequestKeyframe&, json&) {}

void encodeBody(const ClientBye& m, json& j) {
    j["reason"] = m.reason;
}

}  // namespace

std::string encodeClientMessage(const ClientMessage& message) {
    return std::visit(
        [](const auto& m) {
            json j = json::object();
            j["type"] = std::decay_t<decltype(m)>::TYPE;
            j["seq"] = m.seq;
            encodeBody(m, j);
            return detail::dumpJson(j);
        },
        message);
}

}  // namespace obscura::protocol
