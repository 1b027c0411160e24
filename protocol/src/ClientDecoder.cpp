// Decoding of client messages: one decodeBody() per message, following the
// field tables of PROTOCOL.md "Client messages".
#include "obscura/protocol/ClientCodec.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "CommonCodec.h"
#include "JsonReader.h"
#include "JsonText.h"
#include "MessageEnvelope.h"
#include "ViewCodec.h"
#include "obscura/protocol/Base64.h"
#include "obscura/protocol/DicomFields.h"
#include "obscura/protocol/ViewFields.h"

namespace obscura::protocol {
namespace {

using detail::fail;
using detail::indexPath;
using detail::json;
using detail::MAX_COORDINATE;
using detail::ObjectReader;
using detail::requireNonZero;
using detail::vectorLength;

constexpr std::uint32_t MAX_WIRE_VERSION = 0xFFFF;  // frame headers carry it in 16 bits

bool isLowerHex(const std::string& s) {
    for (const char c : s)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

void decodeBody(ObjectReader& r, Hello& m) {
    m.protocolVersion = r.u32("protocol_version", 1, MAX_WIRE_VERSION);
    m.minProtocolVersion = r.u32("min_protocol_version", 1, MAX_WIRE_VERSION, m.protocolVersion);
    if (m.minProtocolVersion > m.protocolVersion)
        fail(ErrorCode::BadValue, "min_protocol_version", "must not exceed protocol_version");
    m.client = r.string("client", true, "");
    if (const json* caps = r.find("capabilities")) {
        const json& list = detail::readArray(*caps, "capabilities", 0, MAX_HELLO_CAPABILITIES);
        for (std::size_t i = 0; i < list.size(); ++i)
            m.capabilities.push_back(detail::readString(list[i], indexPath("capabilities", i),
                                                        MAX_CAPABILITY_CHARS, false));
    }
    // Names this version does not know are skipped: a newer client may list
    // codecs an older server cannot send.
    if (const json* encodings = r.find("encodings")) {
        const json& list = detail::readArray(*encodings, "encodings", 0, MAX_HELLO_CAPABILITIES);
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string name =
                detail::readString(list[i], indexPath("encodings", i), MAX_CAPABILITY_CHARS, false);
            const auto e = enumFromString<Encoding>(name);
            if (e && std::find(m.encodings.begin(), m.encodings.end(), *e) == m.encodings.end())
                m.encodings.push_back(*e);
        }
    }
}

void decodeBody(ObjectReader& r, Auth& m) {
    m.token = r.string("token");
}

void decodeBody(ObjectReader&, ListDatasets&) {}

void decodeBody(ObjectReader& r, OpenDataset& m) {
    m.datasetId = r.string("dataset_id");
    m.labels = r.string("labels", true, "");
}

void decodeBody(ObjectReader& r, UploadBegin& m) {
    m.name = r.string("name");
    m.fileName = r.string("file_name");
    m.totalSize = r.unsignedInt("total_size", 1, std::numeric_limits<std::uint64_t>::max());
    if (m.totalSize > r.limits().maxUploadBytes)
        fail(ErrorCode::TooLarge, "total_size",
             "upload exceeds the limit of " + std::to_string(r.limits().maxUploadBytes) + " bytes");
    m.sha256 = r.string("sha256");
    if (m.sha256.size() != 64 || !isLowerHex(m.sha256))
        fail(ErrorCode::BadValue, "sha256", "must be 64 lowercase hexadecimal digits");
}

void decodeBody(ObjectReader& r, UploadChunk& m) {
    m.uploadId = r.u32("upload_id");
    m.offset = r.unsignedInt("offset", 0, r.limits().maxUploadBytes);
    const json& data = r.require("data");
    if (!data.is_string()) fail(ErrorCode::BadValue, "data", "must be a base64 string");
    // base64 carries 3 bytes per 4 characters; check before decoding.
    const auto& text = data.get_ref<const std::string&>();
    if (text.size() / 4 * 3 > r.limits().maxUploadChunkBytes + 2u)
        fail(ErrorCode::TooLarge, "data",
             "chunk exceeds " + std::to_string(r.limits().maxUploadChunkBytes) + " bytes");
    auto bytes = base64Decode(text);
    if (!bytes) fail(ErrorCode::BadValue, "data", "must be padded standard base64");
    if (bytes->empty()) fail(ErrorCode::BadValue, "data", "must not be empty");
    if (bytes->size() > r.limits().maxUploadChunkBytes)
        fail(ErrorCode::TooLarge, "data",
             "chunk exceeds " + std::to_string(r.limits().maxUploadChunkBytes) + " bytes");
    if (bytes->size() > r.limits().maxUploadBytes - m.offset)
        fail(ErrorCode::TooLarge, "offset", "chunk ends beyond the upload limit");
    m.data = std::move(*bytes);
}

void decodeBody(ObjectReader& r, UploadEnd& m) {
    m.uploadId = r.u32("upload_id");
}

void decodeBody(ObjectReader& r, SetCamera& m) {
    if (r.has("eye") && r.has("orbit"))
        fail(ErrorCode::BadValue, "orbit", "give either eye/target/up or orbit, not both");
    if (r.has("orbit")) {
        ObjectReader o = r.object("orbit");
        Orbit orbit;
        orbit.azimuth = o.number("azimuth", -360.0, 360.0);
        orbit.elevation = o.number("elevation", -90.0, 90.0);
        orbit.distance = o.number("distance", 0.0, MAX_COORDINATE);
        if (orbit.distance <= 0.0)
            fail(ErrorCode::OutOfRange, o.path("distance"), "must be positive");
        orbit.target = o.vec3("target", -MAX_COORDINATE, MAX_COORDINATE, orbit.target);
        o.finish();
        m.pose = orbit;
    } else {
        LookAt look;
        look.eye = r.vec3("eye", -MAX_COORDINATE, MAX_COORDINATE);
        look.target = r.vec3("target", -MAX_COORDINATE, MAX_COORDINATE, look.target);
        look.up = r.vec3("up", -MAX_COORDINATE, MAX_COORDINATE, look.up);
        const Vec3 view{look.target[0] - look.eye[0], look.target[1] - look.eye[1],
                        look.target[2] - look.eye[2]};
        if (vectorLength(view) < 1e-9) fail(ErrorCode::BadValue, "target", "must differ from eye");
        requireNonZero(look.up, "up");
        const Vec3 cross = detail::crossProduct(view, look.up);
        if (vectorLength(cross) < 1e-9 * vectorLength(view) * vectorLength(look.up))
            fail(ErrorCode::BadValue, "up", "must not be parallel to the view direction");
        m.pose = look;
    }
    m.projection = r.enumeration("projection", Projection::Perspective);
    m.fov = r.number("fov", 1.0, 179.0, 45.0);
}

void decodeBody(ObjectReader& r, SetLight& m) {
    m.kind = r.enumeration("kind", LightKind::Directional);
    m.space = r.enumeration("space", LightSpace::Camera);
    if (m.kind == LightKind::Directional) {
        m.direction = r.vec3("direction", -MAX_COORDINATE, MAX_COORDINATE, m.direction);
        requireNonZero(m.direction, "direction");
    } else {
        m.position = r.vec3("position", -MAX_COORDINATE, MAX_COORDINATE, m.position);
    }
    m.color = r.vec3("color", 0.0, 1.0, m.color);
    m.intensity = r.number("intensity", 0.0, 1000.0, m.intensity);
}

void decodeBody(ObjectReader& r, SetTransferFunction& m) {
    detail::decodeTransferFunction(r, m.domain, m.points);
}

void decodeBody(ObjectReader& r, SetMethod& m) {
    m.name = r.string("name");
    if (const json* parameters = r.find("parameters")) {
        if (!parameters->is_object()) fail(ErrorCode::BadValue, "parameters", "must be an object");
        m.parameters = *parameters;
    }
}

void decodeBody(ObjectReader& r, SetViewport& m) {
    m.width = r.u32("width", 1, r.limits().maxViewport);
    m.height = r.u32("height", 1, r.limits().maxViewport);
    if (std::uint64_t{m.width} * m.height > r.limits().maxPixels)
        fail(ErrorCode::TooLarge, "width",
             "width*height exceeds " + std::to_string(r.limits().maxPixels) + " pixels");
}

void decodeBody(ObjectReader& r, SetQuality& m) {
    m.interactiveScale = r.number("interactive_scale", 0.05, 1.0, m.interactiveScale);
    m.stillQuality = r.number("still_quality", 0.25, 8.0, m.stillQuality);
    m.encoding = r.enumeration("encoding", m.encoding);
    m.jpegQuality = r.u32("jpeg_quality", 1, 100, m.jpegQuality);
    m.stillPasses = r.u32("still_passes", 1, MAX_STILL_PASSES, m.stillPasses);
}

void decodeBody(ObjectReader&, RequestStill&) {}
void decodeBody(ObjectReader& r, Screenshot& m) {
    m.annotate = r.boolean("annotate", false);
}
void decodeBody(ObjectReader&, GetStats&) {}

void decodeBody(ObjectReader& r, Pick& m) {
    m.x = r.u32("x", 0, r.limits().maxViewport - 1);
    m.y = r.u32("y", 0, r.limits().maxViewport - 1);
    if (r.has("view")) m.view = viewNameField(r, "view");
}

void decodeBody(ObjectReader& r, FrameAck& m) {
    m.frameId = r.u32("frame_id");
    m.viewId = r.u32("view_id", 0, MAX_VIEW_ID, 0);
    m.heldMs = r.number("held_ms", 0.0, MAX_HELD_MS, 0.0);
}

void decodeBody(ObjectReader& r, JoinSession& m) {
    m.shareToken = r.string("share_token");
    m.role = r.enumeration("role", SessionRole::Viewer);
}

void decodeBody(ObjectReader& r, CancelTask& m) {
    m.taskId = r.u32("task_id");
}

void decodeBody(ObjectReader& r, AddMesh& m) {
    m.name = r.string("name");
    m.source = r.string("source");
    if (r.has("transform")) {
        m.transform = detail::readNumbers<16>(r.require("transform"), r.path("transform"),
                                              -MAX_COORDINATE, MAX_COORDINATE);
        const auto& t = m.transform;
        if (t[12] != 0.0 || t[13] != 0.0 || t[14] != 0.0 || t[15] != 1.0)
            fail(ErrorCode::BadValue, "transform", "must be affine (last row 0 0 0 1)");
        const double det = t[0] * (t[5] * t[10] - t[6] * t[9]) -
                           t[1] * (t[4] * t[10] - t[6] * t[8]) + t[2] * (t[4] * t[9] - t[5] * t[8]);
        if (std::abs(det) < 1e-12) fail(ErrorCode::BadValue, "transform", "must be invertible");
    }
    m.color = r.vec3("color", 0.0, 1.0, m.color);
    m.opacity = r.number("opacity", 0.0, 1.0, m.opacity);
}

void decodeBody(ObjectReader& r, RemoveMesh& m) {
    m.name = r.string("name");
}

void decodeBody(ObjectReader&, CreateShare&) {}

void decodeBody(ObjectReader& r, RevokeShare& m) {
    m.shareToken = r.string("share_token");
}

// A string field checked by one of DicomFields.h's predicates.
template <typename Check>
std::string dicomField(ObjectReader& r, std::string_view key, bool required, Check valid,
                       const char* rule) {
    std::string value = required ? r.string(key) : r.string(key, true, "");
    if (!valid(value)) fail(ErrorCode::BadValue, r.path(key), rule);
    return value;
}

std::string uidField(ObjectReader& r, std::string_view key) {
    return dicomField(r, key, true, isDicomUid,
                      "must be a DICOM UID: 1-64 characters, digit groups separated by '.', "
                      "no leading zeros");
}

void decodeBody(ObjectReader& r, SearchStudies& m) {
    m.pacs = dicomField(r, "pacs", true, isPacsName, "must be 1-64 of A-Z a-z 0-9 . _ -");
    const auto text = [](std::size_t max) {
        return [max](std::string_view s) { return isDicomQueryText(s, max); };
    };
    m.patientName = dicomField(r, "patient_name", false, text(MAX_PERSON_NAME_CHARS),
                               "must be at most 64 bytes without control characters or '\\'");
    m.patientId = dicomField(r, "patient_id", false, text(MAX_PATIENT_ID_CHARS),
                             "must be at most 64 bytes without control characters or '\\'");
    m.modality = dicomField(r, "modality", false, isModality, "must be 0-16 of A-Z 0-9 _ space");
    m.studyDate = dicomField(r, "study_date", false, isStudyDateQuery,
                             "must be YYYYMMDD or a range YYYYMMDD-YYYYMMDD (either end open)");
}

void decodeBody(ObjectReader& r, OpenSeries& m) {
    m.pacs = dicomField(r, "pacs", true, isPacsName, "must be 1-64 of A-Z a-z 0-9 . _ -");
    m.studyUid = uidField(r, "study_uid");
    m.seriesUid = uidField(r, "series_uid");
}

void decodeBody(ObjectReader&, ListPresets&) {}
void decodeBody(ObjectReader&, RequestKeyframe&) {}

void decodeBody(ObjectReader& r, SetOverlays& m) {
    m.slicePlanes = r.boolean("slice_planes", false);
}

void decodeBody(ObjectReader& r, ClientBye& m) {
    m.reason = r.string("reason", true, "");
}

}  // namespace

Expected<Decoded<ClientMessage>> decodeClientMessage(std::string_view text, const Limits& limits) {
    // seq is read before the body, so a message with a bad body still names its seq.
    return detail::decodeEnvelope<ClientMessage>(text, limits, [](ObjectReader& r, auto& message) {
        message.seq = r.u32("seq");
        decodeBody(r, message);
    });
}

std::vector<std::string_view> clientMessageTypes() {
    return detail::messageTypeNames<ClientMessage>();
}

}  // namespace obscura::protocol
