#pragma once
// Value types shared by several messages, and the wire names of every
// enumeration. Numbers are doubles because JSON numbers are; the renderer
// narrows them.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace obscura::protocol {

using Vec3 = std::array<double, 3>;
using Rgba = std::array<double, 4>;

enum class Projection { Perspective, Orthographic };
enum class LightKind { Directional, Point };
// Whether light vectors are in world space or move with the camera (headlight).
enum class LightSpace { World, Camera };
// Transfer-function control point values: [0,1] over the dataset's value
// range, or raw data values.
enum class TfDomain { Normalized, Data };
// Frame payload encodings. The numeric values are the `encoding` byte of the
// binary frame header and never change. H264 is a video stream: Annex-B
// access units that depend on the frames before them (PROTOCOL.md "Video").
enum class Encoding : std::uint8_t { Raw = 0, Jpeg = 1, Png = 2, H264 = 3 };
enum class SessionRole { Viewer };
enum class ViewerChange { Joined, Left };
// Slice views and measurements (PROTOCOL.md "Slice views").
enum class SliceKind { Axial, Coronal, Sagittal, Oblique };
enum class SlabMode { Mip, MinIp, Average };
enum class Interpolation { Trilinear, Nearest };
enum class MeasureKind { Distance, Angle, Region, Value };
enum class RegionShape { Sphere, Box };

// Wire names of each enumeration: one table per enum, used by encoders,
// decoders, the schema consistency test and PROTOCOL.md.
template <typename E>
struct EnumNames;

#define OBSCURA_PROTOCOL_ENUM_NAMES(E, N, ...)                                                \
    template <>                                                                               \
    struct EnumNames<E> {                                                                     \
        static constexpr std::array<std::pair<E, std::string_view>, N> VALUES{{__VA_ARGS__}}; \
    };

OBSCURA_PROTOCOL_ENUM_NAMES(Projection, 2, {Projection::Perspective, "perspective"},
                            {Projection::Orthographic, "orthographic"})
OBSCURA_PROTOCOL_ENUM_NAMES(LightKind, 2, {LightKind::Directional, "directional"},
                            {LightKind::Point, "point"})
OBSCURA_PROTOCOL_ENUM_NAMES(LightSpace, 2, {LightSpace::World, "world"},
                            {LightSpace::Camera, "camera"})
OBSCURA_PROTOCOL_ENUM_NAMES(TfDomain, 2, {TfDomain::Normalized, "normalized"},
                            {TfDomain::Data, "data"})
OBSCURA_PROTOCOL_ENUM_NAMES(Encoding, 4, {Encoding::Raw, "raw"}, {Encoding::Jpeg, "jpeg"},
                            {Encoding::Png, "png"}, {Encoding::H264, "h264"})
OBSCURA_PROTOCOL_ENUM_NAMES(SessionRole, 1, {SessionRole::Viewer, "viewer"})
OBSCURA_PROTOCOL_ENUM_NAMES(ViewerChange, 2, {ViewerChange::Joined, "joined"},
                            {ViewerChange::Left, "left"})
OBSCURA_PROTOCOL_ENUM_NAMES(SliceKind, 4, {SliceKind::Axial, "axial"},
                            {SliceKind::Coronal, "coronal"}, {SliceKind::Sagittal, "sagittal"},
                            {SliceKind::Oblique, "oblique"})
OBSCURA_PROTOCOL_ENUM_NAMES(SlabMode, 3, {SlabMode::Mip, "mip"}, {SlabMode::MinIp, "minip"},
                            {SlabMode::Average, "average"})
OBSCURA_PROTOCOL_ENUM_NAMES(Interpolation, 2, {Interpolation::Trilinear, "trilinear"},
                            {Interpolation::Nearest, "nearest"})
OBSCURA_PROTOCOL_ENUM_NAMES(MeasureKind, 4, {MeasureKind::Distance, "distance"},
                            {MeasureKind::Angle, "angle"}, {MeasureKind::Region, "region"},
                            {MeasureKind::Value, "value"})
OBSCURA_PROTOCOL_ENUM_NAMES(RegionShape, 2, {RegionShape::Sphere, "sphere"},
                            {RegionShape::Box, "box"})
#undef OBSCURA_PROTOCOL_ENUM_NAMES

// Whether decoded pixels differ from the rendered ones (no pixel checksum).
constexpr bool isLossy(Encoding e) {
    return e == Encoding::Jpeg || e == Encoding::H264;
}

template <typename E>
constexpr std::string_view toString(E value) {
    for (const auto& [v, name] : EnumNames<E>::VALUES)
        if (v == value) return name;
    return "?";
}

template <typename E>
constexpr std::optional<E> enumFromString(std::string_view name) {
    for (const auto& [v, n] : EnumNames<E>::VALUES)
        if (n == name) return v;
    return std::nullopt;
}

// Voxel-value histogram of a dataset: `bins` equal-width bins over
// `valueRange` (first bin starts at min, last ends at max), counts of voxels.
struct DatasetHistogram {
    std::vector<std::uint64_t> bins;
    std::array<double, 2> valueRange{0.0, 0.0};
    bool operator==(const DatasetHistogram&) const = default;
};

// One entry of the dataset catalog (`datasets`, `dataset_opened`,
// `upload_complete`).
struct DatasetInfo {
    std::string id;
    std::string name;
    std::array<std::uint32_t, 3> dims{1, 1, 1};  // voxels along x, y, z
    // Voxel type, e.g. "uint8", "uint16", "int16", "float32". A string, not an
    // enum, so a server adding a type does not break older clients.
    std::string voxelType = "uint8";
    std::string modality;                             // "CT", "MR", "synthetic", ... or empty
    Vec3 spacing{1.0, 1.0, 1.0};                      // voxel size in millimetres
    std::optional<std::array<double, 2>> valueRange;  // [min, max] scalar, when known
    // Sent with dataset_opened and upload_complete (the transfer-function
    // editor draws it); absent in `datasets` lists.
    std::optional<DatasetHistogram> histogram;

    bool operator==(const DatasetInfo&) const = default;
};

// One series of a PACS study (`studies`, docs/pacs.md).
struct PacsSeries {
    std::string seriesUid;  // DICOM UID
    std::string modality;
    std::string description;
    std::uint32_t instances = 0;  // images in the series, 0 when the PACS did not say
    bool operator==(const PacsSeries&) const = default;
};

// One study a PACS search found. Only these fields leave the server: no
// patient id, birth date or other demographics.
struct PacsStudy {
    std::string studyUid;  // DICOM UID
    std::string patientName;
    std::string studyDate;  // YYYYMMDD or empty
    std::string modality;   // the modalities of its series, comma-separated
    std::vector<PacsSeries> series;
    bool operator==(const PacsStudy&) const = default;
};

struct TfPoint {
    double value = 0.0;
    Rgba rgba{0.0, 0.0, 0.0, 0.0};  // each in [0, 1], straight (not premultiplied) alpha
    bool operator==(const TfPoint&) const = default;
};

// A transfer function the server offers by name (`presets`, PROTOCOL.md
// "Presets"): `domain` and `points` are what set_tf takes, so a client
// applies one by sending them back.
struct TfPreset {
    std::string name;
    std::string description;  // one line for a menu, or empty
    std::string modality;     // the modality it suits ("CT", "MR"), or empty
    TfDomain domain = TfDomain::Normalized;
    std::vector<TfPoint> points;  // values non-decreasing
    bool operator==(const TfPreset&) const = default;
};

}  // namespace obscura::protocol
