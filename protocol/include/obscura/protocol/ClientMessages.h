#pragma once
// Messages a client sends (PROTOCOL.md "Client messages"). Each struct's TYPE
// is its wire `type`; every one carries the client's `seq` (uint32, strictly
// increasing within a connection). A changed meaning gets a new struct and a
// new TYPE, never an edit of an old one, so older peers keep working.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "obscura/protocol/Types.h"
#include "obscura/protocol/Version.h"

namespace obscura::protocol {

struct Hello {
    static constexpr std::string_view TYPE = "hello";
    std::uint32_t seq = 0;
    // The client speaks every version in [minProtocolVersion, protocolVersion].
    std::uint32_t protocolVersion = PROTOCOL_VERSION;
    std::uint32_t minProtocolVersion = MIN_PROTOCOL_VERSION;
    std::string client;  // free-form name/version, for logs
    // Optional behaviours the client opts in to, e.g. "views" (slice views
    // and 52-byte frame headers, PROTOCOL.md "Slice views").
    std::vector<std::string> capabilities = {};
    // The frame encodings the client decodes (PROTOCOL.md "Video"); empty:
    // an older client, which decodes raw, jpeg and png. The server sends h264
    // only to a client that lists it.
    std::vector<Encoding> encodings = {};
    bool operator==(const Hello&) const = default;
};

struct Auth {
    static constexpr std::string_view TYPE = "auth";
    std::uint32_t seq = 0;
    std::string token;
    bool operator==(const Auth&) const = default;
};

struct ListDatasets {
    static constexpr std::string_view TYPE = "list_datasets";
    std::uint32_t seq = 0;
    bool operator==(const ListDatasets&) const = default;
};

struct OpenDataset {
    static constexpr std::string_view TYPE = "open_dataset";
    std::uint32_t seq = 0;
    std::string datasetId;
    // Optional catalog id of a label volume (uint8/uint16 structure ids, the
    // dataset's dims) for structure selection (vom `structure`); "" = none.
    std::string labels = {};  // (defaulted: OpenDataset{seq, id} stays complete)
    bool operator==(const OpenDataset&) const = default;
};

struct UploadBegin {
    static constexpr std::string_view TYPE = "upload_begin";
    std::uint32_t seq = 0;
    std::string name;      // catalog name of the new dataset
    std::string fileName;  // its extension selects the loader, e.g. "head.nrrd"
    std::uint64_t totalSize = 0;
    std::string sha256;  // 64 lowercase hex digits of the whole file
    bool operator==(const UploadBegin&) const = default;
};

// One piece of an upload: as JSON (`data` in base64) or as a binary message
// (UploadChunkFrame.h); both decode to this struct.
struct UploadChunk {
    static constexpr std::string_view TYPE = "upload_chunk";
    std::uint32_t seq = 0;
    std::uint32_t uploadId = 0;
    std::uint64_t offset = 0;  // byte offset of data in the file
    std::vector<std::uint8_t> data;
    bool operator==(const UploadChunk&) const = default;
};

struct UploadEnd {
    static constexpr std::string_view TYPE = "upload_end";
    std::uint32_t seq = 0;
    std::uint32_t uploadId = 0;
    bool operator==(const UploadEnd&) const = default;
};

// Camera pose given as eye/target/up.
struct LookAt {
    Vec3 eye{0.0, 0.0, 3.0};
    Vec3 target{0.0, 0.0, 0.0};
    Vec3 up{0.0, 1.0, 0.0};
    bool operator==(const LookAt&) const = default;
};

// Camera pose given as angles around a target: azimuth about +y from +z
// towards +x, elevation above the xz plane, both in degrees.
struct Orbit {
    double azimuth = 0.0;
    double elevation = 0.0;
    double distance = 3.0;
    Vec3 target{0.0, 0.0, 0.0};
    bool operator==(const Orbit&) const = default;
};

struct SetCamera {
    static constexpr std::string_view TYPE = "set_camera";
    std::uint32_t seq = 0;
    std::variant<LookAt, Orbit> pose;
    Projection projection = Projection::Perspective;
    // Vertical field of view in degrees; for orthographic projection the view
    // height is the one this fov gives at the target distance.
    double fov = 45.0;
    bool operator==(const SetCamera&) const = default;
};

struct SetLight {
    static constexpr std::string_view TYPE = "set_light";
    std::uint32_t seq = 0;
    LightKind kind = LightKind::Directional;
    LightSpace space = LightSpace::Camera;
    Vec3 direction{0.0, 0.0, -1.0};  // directional: the way light travels
    Vec3 position{0.0, 0.0, 3.0};    // point
    Vec3 color{1.0, 1.0, 1.0};
    double intensity = 1.0;
    bool operator==(const SetLight&) const = default;
};

struct SetTransferFunction {
    static constexpr std::string_view TYPE = "set_tf";
    std::uint32_t seq = 0;
    TfDomain domain = TfDomain::Normalized;
    std::vector<TfPoint> points;  // values non-decreasing
    bool operator==(const SetTransferFunction&) const = default;
};

struct SetMethod {
    static constexpr std::string_view TYPE = "set_method";
    std::uint32_t seq = 0;
    std::string name;
    // Checked against the method's schema by validateMethodParameters(), not
    // by the decoder, which does not know the server's methods.
    nlohmann::json parameters = nlohmann::json::object();
    bool operator==(const SetMethod&) const = default;
};

struct SetViewport {
    static constexpr std::string_view TYPE = "set_viewport";
    std::uint32_t seq = 0;
    std::uint32_t width = 1;
    std::uint32_t height = 1;
    bool operator==(const SetViewport&) const = default;
};

inline constexpr std::uint32_t MAX_STILL_PASSES = 16;  // set_quality's still_passes

struct SetQuality {
    static constexpr std::string_view TYPE = "set_quality";
    std::uint32_t seq = 0;
    double interactiveScale = 0.5;  // resolution factor while interacting
    double stillQuality = 1.0;      // sampling-rate factor of final frames
    Encoding encoding = Encoding::Jpeg;
    std::uint32_t jpegQuality = 85;
    // Jittered passes the idle still is refined over, one progressive frame
    // each (PROTOCOL.md "Progressive frames"); 1: one pass, no refinement.
    std::uint32_t stillPasses = 4;
    bool operator==(const SetQuality&) const = default;
};

// Renders a final-quality frame in the current encoding.
struct RequestStill {
    static constexpr std::string_view TYPE = "request_still";
    std::uint32_t seq = 0;
    bool operator==(const RequestStill&) const = default;
};

// Renders a final-quality lossless frame: PNG with the pixel checksum.
// `annotate`: a second frame follows with the same id, flag `annotated`,
// the same pixels with burned-in annotations (orientation, scale, method,
// preset); the first frame, which carries the checksum, is never changed.
struct Screenshot {
    static constexpr std::string_view TYPE = "screenshot";
    std::uint32_t seq = 0;
    bool annotate = false;
    bool operator==(const Screenshot&) const = default;
};

struct Pick {
    static constexpr std::string_view TYPE = "pick";
    std::uint32_t seq = 0;
    std::uint32_t x = 0;  // pixel of the current viewport, origin top-left
    std::uint32_t y = 0;
    // A slice view's name (set_view): x, y are pixels of that view, and the
    // pick moves the linked views. "" = the 3D view.
    std::string view = {};
    bool operator==(const Pick&) const = default;
};

struct GetStats {
    static constexpr std::string_view TYPE = "get_stats";
    std::uint32_t seq = 0;
    bool operator==(const GetStats&) const = default;
};

// Flow control: the client has drawn this frame (PROTOCOL.md "Flow control").
inline constexpr double MAX_HELD_MS = 60000.0;  // frame_ack's held_ms

struct FrameAck {
    static constexpr std::string_view TYPE = "frame_ack";
    std::uint32_t seq = 0;
    std::uint32_t frameId = 0;
    std::uint32_t viewId = 0;  // the frame header's view_id: 0 the 3D view, else a slice view
    // Milliseconds the client held the frame between receiving its last
    // byte and sending this ack (decode, display, its own queue): the
    // server takes them out of the link's share of the ack delay.
    double heldMs = 0.0;
    bool operator==(const FrameAck&) const = default;
};

// Watch another session: `shareToken` is a token its owner created with
// create_share (PROTOCOL.md "Shared sessions"); session ids grant nothing.
struct JoinSession {
    static constexpr std::string_view TYPE = "join_session";
    std::uint32_t seq = 0;
    std::string shareToken;
    SessionRole role = SessionRole::Viewer;
    bool operator==(const JoinSession&) const = default;
};

// The owner asks for a token that lets one more viewer join (share_created).
struct CreateShare {
    static constexpr std::string_view TYPE = "create_share";
    std::uint32_t seq = 0;
    bool operator==(const CreateShare&) const = default;
};

// The owner withdraws a token: nobody can join with it any more, and the
// viewers who joined with it are closed (share_revoked).
struct RevokeShare {
    static constexpr std::string_view TYPE = "revoke_share";
    std::uint32_t seq = 0;
    std::string shareToken;
    bool operator==(const RevokeShare&) const = default;
};

struct CancelTask {
    static constexpr std::string_view TYPE = "cancel_task";
    std::uint32_t seq = 0;
    std::uint32_t taskId = 0;
    bool operator==(const CancelTask&) const = default;
};

// A triangle mesh into the scene (docs/meshes.md), answered by mesh_added.
// `source`: "demo:implant", "demo:plate", or a .stl / .obj path relative to
// the server's data directory.
struct AddMesh {
    static constexpr std::string_view TYPE = "add_mesh";
    std::uint32_t seq = 0;
    std::string name;  // unique in the scene; an existing name is replaced
    std::string source;
    // Row-major 4x4, mesh coordinates -> the volume's local frame (mm,
    // index axes, origin at the volume's centre); affine, invertible.
    std::array<double, 16> transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    Vec3 color{0.85, 0.85, 0.8};
    double opacity = 1.0;
    bool operator==(const AddMesh&) const = default;
};

struct RemoveMesh {
    static constexpr std::string_view TYPE = "remove_mesh";
    std::uint32_t seq = 0;
    std::string name;
    bool operator==(const RemoveMesh&) const = default;
};

// Searches a configured PACS node for studies (docs/pacs.md), answered by
// `studies`. Empty filters are not sent to the PACS.
struct SearchStudies {
    static constexpr std::string_view TYPE = "search_studies";
    std::uint32_t seq = 0;
    std::string pacs;              // node name from the server config
    std::string patientName = {};  // DICOM PN match, '*' and '?' wildcards
    std::string patientId = {};
    std::string modality = {};   // e.g. "CT"
    std::string studyDate = {};  // YYYYMMDD, or a range YYYYMMDD-YYYYMMDD (either end open)
    bool operator==(const SearchStudies&) const = default;
};

// Retrieves one series from a PACS node into the server's cache and opens
// it, answered by `progress` (instances received / total) and then
// `dataset_opened`; cancel_task with the progress task_id stops it.
struct OpenSeries {
    static constexpr std::string_view TYPE = "open_series";
    std::uint32_t seq = 0;
    std::string pacs;
    std::string studyUid;
    std::string seriesUid;
    bool operator==(const OpenSeries&) const = default;
};

// Asks for the server's transfer-function presets, answered by `presets`.
struct ListPresets {
    static constexpr std::string_view TYPE = "list_presets";
    std::uint32_t seq = 0;
    bool operator==(const ListPresets&) const = default;
};

struct ClientBye {
    static constexpr std::string_view TYPE = "bye";
    std::uint32_t seq = 0;
    std::string reason;
    bool operator==(const ClientBye&) const = default;
};

// --- Slice views and measurements (PROTOCOL.md "Slice views") -------------

// Creates or changes a slice view of the open dataset, in patient space
// (LPS, mm). Absent geometry keeps the view's current value (a new view:
// through the volume centre, the kind's standard orientation, a field of
// view holding the whole volume, the dataset's value range as window).
struct SetView {
    static constexpr std::string_view TYPE = "set_view";
    std::uint32_t seq = 0;
    std::string view;  // 1..32 of [a-z0-9_-]
    SliceKind kind = SliceKind::Axial;
    std::optional<Vec3> center = {};  // image centre, patient mm
    std::optional<Vec3> normal = {};  // towards the viewer
    std::optional<Vec3> up = {};      // image up; not parallel to normal
    std::optional<double> fov = {};   // image height, mm; width follows width/height
    double slabMm = 0.0;
    SlabMode slabMode = SlabMode::Average;
    std::optional<double> window = {};  // data units, > 0
    std::optional<double> level = {};
    Interpolation interpolation = Interpolation::Trilinear;
    std::uint32_t width = 256;
    std::uint32_t height = 256;
    bool link = true;  // picks in other views move this one
    bool operator==(const SetView&) const = default;
};

struct RemoveView {
    static constexpr std::string_view TYPE = "remove_view";
    std::uint32_t seq = 0;
    std::string view;
    bool operator==(const RemoveView&) const = default;
};

// A point of a measurement: patient mm, or a pixel of a slice view (mapped
// by that view's pixel_to_patient).
struct ViewPixel {
    std::string view;
    double x = 0.0;  // continuous pixel coordinates, origin top-left
    double y = 0.0;
    bool operator==(const ViewPixel&) const = default;
};
using MeasurePoint = std::variant<Vec3, ViewPixel>;

struct MeasureRegion {
    RegionShape shape = RegionShape::Sphere;
    Vec3 center{0.0, 0.0, 0.0};
    double radius = 0.0;                      // sphere, mm
    Vec3 halfSize{0.0, 0.0, 0.0};             // box, mm along each axis
    std::optional<std::array<Vec3, 3>> axes;  // box edges; absent: patient axes
    // Region drawn on a slice view: set when the measure's two points give
    // the region (sphere: centre and rim; box: opposite corners on one
    // view), and center/radius/halfSize/axes are unused. depthMm: the box's
    // extent along the view's normal; absent: the view's slab (or a voxel).
    bool fromPoints = false;  // (defaulted: the five-member form stays complete)
    std::optional<double> depthMm = {};
    bool operator==(const MeasureRegion&) const = default;
};

// Answered by `measurement`. Points: distance 2, angle 3 (a, vertex, b),
// value 1, region none (it takes `region`) or 2 (region.fromPoints).
struct Measure {
    static constexpr std::string_view TYPE = "measure";
    std::uint32_t seq = 0;
    MeasureKind kind = MeasureKind::Distance;
    std::vector<MeasurePoint> points;
    std::optional<MeasureRegion> region;
    Interpolation interpolation = Interpolation::Trilinear;  // value
    std::string id = {};                                     // echoed, for the client's list
    bool operator==(const Measure&) const = default;
};

// What the 3D view draws over the volume (docs/mpr.md section 10).
// `slice_planes`: each slice view's plane, clipped to the volume box, as an
// outline in the view's colour. Off until a client turns it on.
struct SetOverlays {
    static constexpr std::string_view TYPE = "set_overlays";
    std::uint32_t seq = 0;
    bool slicePlanes = false;
    bool operator==(const SetOverlays&) const = default;
};

// Video (PROTOCOL.md "Video"): the client lost its decoder's reference (a
// decode error, a frame it could not use); the next video frame is an IDR.
struct RequestKeyframe {
    static constexpr std::string_view TYPE = "request_keyframe";
    std::uint32_t seq = 0;
    bool operator==(const RequestKeyframe&) const = default;
};

using ClientMessage =
    std::variant<Hello, Auth, ListDatasets, OpenDataset, UploadBegin, UploadChunk, UploadEnd,
                 SetCamera, SetLight, SetTransferFunction, SetMethod, SetViewport, SetQuality,
                 RequestStill, Screenshot, Pick, GetStats, FrameAck, JoinSession, CancelTask,
                 ClientBye, AddMesh, RemoveMesh, CreateShare, RevokeShare, SearchStudies,
                 OpenSeries, ListPresets, SetView, RemoveView, Measure, SetOverlays,
                 RequestKeyframe>;

// The seq of any client message.
inline std::uint32_t seqOf(const ClientMessage& message) {
    return std::visit([](const auto& m) { return m.seq; }, message);
}
inline std::string_view typeOf(const ClientMessage& message) {
    return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::TYPE; }, message);
}

}  // namespace obscura::protocol
