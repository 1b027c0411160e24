#pragma once
// Messages a server sends (PROTOCOL.md "Server messages"). Replies carry the
// seq of the input they answer; unsolicited messages have no seq. Rendered
// frames are binary (FrameHeader.h), not listed here.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "obscura/protocol/ErrorCode.h"
#include "obscura/protocol/Limits.h"
#include "obscura/protocol/Types.h"
#include "obscura/protocol/Version.h"

namespace obscura::protocol {

struct Capabilities {
    // The renderer's method descriptions, opaque to the protocol except that
    // each is an object with a string `name` and an array `parameters` of
    // [{name,type,min,max,default,choices,help}] (ParameterValidation.h).
    nlohmann::json methods = nlohmann::json::array();
    std::vector<Encoding> encodings{Encoding::Jpeg, Encoding::Png, Encoding::Raw};
    Limits limits;
    // Optional features, e.g. "upload", "shared_sessions", "pick".
    std::vector<std::string> features;
    bool operator==(const Capabilities&) const = default;
};

struct Welcome {
    static constexpr std::string_view TYPE = "welcome";
    std::uint32_t seq = 0;                             // of the hello
    std::uint32_t protocolVersion = PROTOCOL_VERSION;  // the negotiated version
    std::string server;                                // free-form name/version
    std::string sessionId;                             // for join_session by viewers
    bool authRequired = false;
    Capabilities capabilities;
    bool operator==(const Welcome&) const = default;
};

struct AuthOk {
    static constexpr std::string_view TYPE = "auth_ok";
    std::uint32_t seq = 0;
    std::string user;
    bool operator==(const AuthOk&) const = default;
};

struct Datasets {
    static constexpr std::string_view TYPE = "datasets";
    std::uint32_t seq = 0;
    std::vector<DatasetInfo> datasets;
    bool operator==(const Datasets&) const = default;
};

struct DatasetOpened {
    static constexpr std::string_view TYPE = "dataset_opened";
    std::uint32_t seq = 0;
    DatasetInfo dataset;
    // The preset (a `presets` name) the server applied to the dataset, so a
    // client shows the transfer function it sees; empty: none or unknown.
    std::string preset = {};  // (defaulted: DatasetOpened{seq, info} stays complete)
    // Orientation cube and labels of the 3D view: row-major rotation taking a
    // patient (LPS) direction into the 3D view's world frame (set_camera's).
    std::optional<std::array<double, 9>> patientToWorld = {};
    bool operator==(const DatasetOpened&) const = default;
};

struct UploadAccepted {
    static constexpr std::string_view TYPE = "upload_accepted";
    std::uint32_t seq = 0;
    std::uint32_t uploadId = 0;
    std::uint32_t maxChunkBytes = 0;
    bool operator==(const UploadAccepted&) const = default;
};

struct UploadComplete {
    static constexpr std::string_view TYPE = "upload_complete";
    std::uint32_t seq = 0;  // of the upload_end
    std::uint32_t uploadId = 0;
    DatasetInfo dataset;
    bool operator==(const UploadComplete&) const = default;
};

// A long task (loading, preprocessing, upload verification) moved on.
struct Progress {
    static constexpr std::string_view TYPE = "progress";
    std::optional<std::uint32_t> seq;  // of the input that started the task
    std::uint32_t taskId = 0;
    double fraction = 0.0;  // [0, 1]; 1 means done
    std::string message;
    // Progressive refinement (task_id 0, PROTOCOL.md "Progressive frames"):
    // the frame this describes, the samples per pixel accumulated in it and
    // the estimated standard error of its pixel means. Absent otherwise.
    std::optional<std::uint32_t> frameId;
    std::optional<std::uint64_t> samples;
    std::optional<double> standardError;
    bool operator==(const Progress&) const = default;
};

struct ErrorMessage {
    static constexpr std::string_view TYPE = "error";
    std::optional<std::uint32_t> seq;  // of the refused input, when known
    ErrorCode code = ErrorCode::Internal;
    std::string message;
    std::string field;  // path of the offending field, or empty
    bool operator==(const ErrorMessage&) const = default;
};

struct PickResult {
    static constexpr std::string_view TYPE = "pick_result";
    std::uint32_t seq = 0;
    bool hit = false;
    // Present only when hit.
    Vec3 position{0.0, 0.0, 0.0};                 // world space
    std::array<std::uint32_t, 3> voxel{0, 0, 0};  // index into the dataset
    double value = 0.0;                           // scalar at the voxel, data units
    // The pick's slice view ("" = the 3D view); `position` is then in
    // patient mm (LPS) and `value` trilinear at it.
    std::string view = {};
    bool operator==(const PickResult&) const = default;
};

// The server's estimate of a session's link and what it chose for it
// (docs/streaming.md "Adaptation"), in `stats.session.link`.
struct LinkStats {
    double rttMs = 0.0;              // smoothed frame-to-ack delay
    double rttMinMs = 0.0;           // its minimum over the last 10 s
    double deliveryKbps = 0.0;       // delivery rate (a lower bound while the link idles)
    double latencyEstimateMs = 0.0;  // input to frame shown, as the server estimates it
    double targetLatencyMs = 0.0;    // config target_latency_ms; 0: adaptation off
    std::uint32_t level = 0;         // 0: the client's own quality, higher: fewer bytes
    double scaleFactor = 1.0;        // on the client's interactive_scale
    std::uint32_t jpegQuality = 0;   // the interactive JPEG quality now used
    std::uint32_t videoKbps = 0;     // the video bitrate cap now used (0: no video yet)
    std::uint64_t changes = 0;       // level changes so far
    double clientHeldMs = 0.0;       // smoothed frame_ack held_ms: the client's own time
    bool operator==(const LinkStats&) const = default;
};

// The asking session's own figures in `stats` (the server's scheduler,
// docs/server.md "Many users"): percentiles over its recent frames, in µs.
struct SessionStats {
    std::uint32_t queueWaitP50Us = 0;  // input arrival to render start
    std::uint32_t queueWaitP95Us = 0;
    std::uint32_t renderP50Us = 0;
    std::uint32_t renderP95Us = 0;
    std::uint32_t encodeP50Us = 0;
    std::uint32_t encodeP95Us = 0;
    std::uint32_t latencyP50Us = 0;  // input arrival to the frame handed to the connection
    std::uint32_t latencyP95Us = 0;
    // Each turn on the render thread (a frame, or one slice of a long one).
    std::uint32_t sliceP50Us = 0;
    std::uint32_t sliceP95Us = 0;
    std::uint32_t sliceMaxUs = 0;
    std::uint64_t framesRendered = 0;
    std::uint64_t framesDropped = 0;  // states never drawn: the window was full
    double renderSeconds = 0.0;       // render time charged to it (fair share)
    std::optional<LinkStats> link;
    bool operator==(const SessionStats&) const = default;
};

// What the server's bricked renderer streams (docs/large-volumes.md
// "Statistics"), in `stats.bricks`: absent until a bricked volume is drawn.
struct BrickStats {
    std::uint64_t residentBytes = 0;  // voxels of the bricks resident in GPU brick pools
    std::uint64_t streamedTotal = 0;  // bricks uploaded to a pool so far
    double streamedPerSecond = 0.0;   // bricks uploaded per second, over the last 5 s
    double hitRate = 0.0;             // rays' brick lookups that found the brick resident
    double cpuCacheHitRate = 0.0;     // brick reads served by the CPU brick cache
    bool operator==(const BrickStats&) const = default;
};

// The server's GPU structure cache (docs/large-volumes.md "GPU memory budget"),
// in `stats.structures`: what is resident, by kind of structure (the
// volume's "scalar" texture, "gradient", "bricks", each method's own:
// "lightvol", "opacity", ...), against the budget.
struct StructureKindBytes {
    std::string kind;
    std::uint64_t residentBytes = 0;
    bool operator==(const StructureKindBytes&) const = default;
};
inline constexpr std::size_t MAX_STRUCTURE_KINDS = 256;

struct StructureStats {
    std::uint64_t budgetBytes = 0;  // gpu_memory_budget_mb (LRU eviction above it)
    std::uint64_t residentBytes = 0;
    std::vector<StructureKindBytes> kinds;  // by name; at most MAX_STRUCTURE_KINDS
    std::uint64_t hits = 0;                 // lookups that found the structure
    std::uint64_t misses = 0;               // lookups that built it
    std::uint64_t evictions = 0;            // structures evicted under the budget
    bool operator==(const StructureStats&) const = default;
};

struct Stats {
    static constexpr std::string_view TYPE = "stats";
    std::uint32_t seq = 0;
    double fps = 0.0;
    std::uint64_t framesRendered = 0;
    std::uint64_t framesSent = 0;
    std::uint64_t framesDropped = 0;
    std::uint64_t bytesSent = 0;
    std::uint32_t renderUs = 0;  // mean over the last second
    std::uint32_t encodeUs = 0;
    std::uint64_t gpuMemoryBytes = 0;
    std::uint32_t sessions = 0;
    std::optional<SessionStats> session;
    std::optional<BrickStats> bricks;
    std::optional<StructureStats> structures;
    bool operator==(const Stats&) const = default;
};

struct SessionJoined {
    static constexpr std::string_view TYPE = "session_joined";
    std::uint32_t seq = 0;
    std::string sessionId;
    SessionRole role = SessionRole::Viewer;
    std::uint32_t viewers = 0;  // viewers now in the session, this one included
    bool operator==(const SessionJoined&) const = default;
};

// Answer to create_share: the token a viewer names in join_session.
struct ShareCreated {
    static constexpr std::string_view TYPE = "share_created";
    std::uint32_t seq = 0;
    std::string shareToken;
    bool operator==(const ShareCreated&) const = default;
};

// Answer to revoke_share: how many viewers that token's viewers were closed.
struct ShareRevoked {
    static constexpr std::string_view TYPE = "share_revoked";
    std::uint32_t seq = 0;
    std::string shareToken;
    std::uint32_t viewersClosed = 0;
    bool operator==(const ShareRevoked&) const = default;
};

// To a session's owner: a viewer joined or left; `viewers` is the count now.
struct ViewerEvent {
    static constexpr std::string_view TYPE = "viewer_event";
    ViewerChange event = ViewerChange::Joined;
    std::uint32_t viewers = 0;
    bool operator==(const ViewerEvent&) const = default;
};

// Answer to add_mesh.
struct MeshAdded {
    static constexpr std::string_view TYPE = "mesh_added";
    std::uint32_t seq = 0;
    std::string name;
    std::uint64_t triangles = 0;
    bool operator==(const MeshAdded&) const = default;
};

// Answer to search_studies: at most the server's configured number of
// studies, each with its series.
struct Studies {
    static constexpr std::string_view TYPE = "studies";
    std::uint32_t seq = 0;
    std::vector<PacsStudy> studies;
    bool operator==(const Studies&) const = default;
};

// Answer to list_presets: every transfer-function preset of the server, in
// the order a menu shows them.
inline constexpr std::size_t MAX_PRESETS = 256;
struct Presets {
    static constexpr std::string_view TYPE = "presets";
    std::uint32_t seq = 0;
    std::vector<TfPreset> presets;
    bool operator==(const Presets&) const = default;
};

struct ServerBye {
    static constexpr std::string_view TYPE = "bye";
    std::string reason;  // e.g. "idle_timeout", "shutdown"
    bool operator==(const ServerBye&) const = default;
};

// --- Slice views and measurements (PROTOCOL.md "Slice views") -------------

// Where another slice view's plane cuts this view, in this view's pixels.
struct ReferenceLine {
    std::string view;
    std::array<double, 2> from{0.0, 0.0};
    std::array<double, 2> to{0.0, 0.0};
    bool operator==(const ReferenceLine&) const = default;
};

// A slice view's effective geometry and overlay data: after each set_view
// (seq of it) and after a pick moved it (seq of the pick). Frames of the
// view carry `view_id` in their header.
struct ViewStateMessage {
    static constexpr std::string_view TYPE = "view_state";
    std::uint32_t seq = 0;
    std::string view;
    std::uint32_t viewId = 1;  // 1..65535
    SliceKind kind = SliceKind::Axial;
    Vec3 center{0.0, 0.0, 0.0};
    Vec3 normal{0.0, 0.0, -1.0};
    Vec3 up{0.0, -1.0, 0.0};
    double fov = 1.0;  // image height, mm
    std::uint32_t width = 1;
    std::uint32_t height = 1;
    double slabMm = 0.0;
    SlabMode slabMode = SlabMode::Average;
    std::uint32_t slabSamples = 1;
    double window = 1.0;
    double level = 0.0;
    bool link = true;
    // Patient directions of the image edges, e.g. "R", "L", "A", "P", "AS".
    std::array<std::string, 4> labels;                      // left, right, top, bottom
    std::array<double, 9> cube{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, patient -> screen
    Vec3 topLeft{0.0, 0.0, 0.0};                            // patient mm of pixel coordinate (0, 0)
    Vec3 stepX{1.0, 0.0, 0.0};                              // mm per pixel to the right
    Vec3 stepY{0.0, 1.0, 0.0};                              // mm per pixel down
    std::vector<ReferenceLine> referenceLines;
    bool operator==(const ViewStateMessage&) const = default;
};

struct ViewRemoved {
    static constexpr std::string_view TYPE = "view_removed";
    std::uint32_t seq = 0;
    std::string view;
    bool operator==(const ViewRemoved&) const = default;
};

// Answer to measure, in patient mm and data units; the members of its kind.
struct Measurement {
    static constexpr std::string_view TYPE = "measurement";
    std::uint32_t seq = 0;
    std::string id;
    MeasureKind kind = MeasureKind::Distance;
    std::vector<Vec3> points;  // the measured points in patient mm (pixels mapped)
    std::optional<double> distanceMm;
    std::optional<double> angleDegrees;
    std::optional<double> value;                        // value
    std::optional<std::array<std::uint32_t, 3>> voxel;  // value: the voxel holding the point
    std::optional<Vec3> index;                          // value: continuous voxel index
    std::optional<std::uint64_t> count;                 // region: voxels included
    std::optional<std::uint64_t> nonFinite;             // region: NaN/Inf voxels left out
    std::optional<double> mean, min, max, stddev;       // region; absent when count is 0
    std::optional<double> volumeMm3;                    // region
    std::string unit;                                   // "HU" for a rescaled CT, else ""
    bool operator==(const Measurement&) const = default;
};

using ServerMessage =
    std::variant<Welcome, AuthOk, Datasets, DatasetOpened, UploadAccepted, UploadComplete, Progress,
                 ErrorMessage, PickResult, Stats, SessionJoined, ServerBye, MeshAdded, ShareCreated,
                 ShareRevoked, ViewerEvent, Studies, Presets, ViewStateMessage, ViewRemoved,
                 Measurement>;

inline std::string_view typeOf(const ServerMessage& message) {
    return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::TYPE; }, message);
}

}  // namespace obscura::protocol
