#include "ProtocolSamples.h"

namespace obscura::protocol::test {

nlohmann::json sampleMethods() {
    return nlohmann::json::parse(R"([
      {"name": "phong", "description": "Phong shading",
       "parameters": [
         {"name": "shininess", "type": "float", "min": 1, "max": 128, "default": 32, "help": "exponent"},
         {"name": "steps", "type": "int", "min": 1, "max": 4096, "default": 512, "help": ""},
         {"name": "shadows", "type": "bool", "default": false, "help": ""},
         {"name": "tint", "type": "color", "min": 0, "max": 1, "default": [1, 1, 1], "help": ""},
         {"name": "mode", "type": "enum", "choices": ["mip", "dvr"], "default": "dvr", "help": ""}
       ],
       "structures": [{"name": "gradient", "invalidatedBy": ["volume"], "memory": "4 B/voxel"}]},
      {"name": "ea", "description": "emission-absorption", "parameters": [], "structures": []}
    ])");
}

std::vector<ClientMessage> clientSamples() {
    std::vector<ClientMessage> s;
    s.push_back(Hello{1, 3, 1, "obscura-cli 0.1"});
    s.push_back(Auth{2, "secret-token"});
    s.push_back(ListDatasets{3});
    s.push_back(OpenDataset{4, "ct-head"});
    s.push_back(OpenDataset{4, "ct-head", "ct-head-labels"});
    s.push_back(UploadBegin{5, "My head", "head.nrrd", 123456,
                            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"});
    s.push_back(UploadChunk{6, 7, 4096, {0, 1, 2, 254, 255}});
    s.push_back(UploadEnd{7, 7});
    s.push_back(SetCamera{8, LookAt{{1.5, -2, 3.25}, {0.1, 0.2, 0.3}, {0, 0, 1}},
                          Projection::Orthographic, 30.5});
    s.push_back(SetCamera{9, Orbit{-45, 12.5, 2.75, {0.5, 0.5, 0.5}}, Projection::Perspective, 60});
    s.push_back(SetLight{10,
                         LightKind::Directional,
                         LightSpace::World,
                         {0.5, -1, -0.25},
                         SetLight{}.position,
                         {1, 0.9, 0.8},
                         2.5});
    s.push_back(SetLight{11,
                         LightKind::Point,
                         LightSpace::Camera,
                         SetLight{}.direction,
                         {1, 2, 3},
                         {0.2, 0.4, 0.6},
                         10});
    s.push_back(SetTransferFunction{12,
                                    TfDomain::Normalized,
                                    {{0.0, {0, 0, 0, 0}},
                                     {0.25, {1, 0, 0, 0.1}},
                                     {0.25, {1, 0.5, 0, 0.2}},
                                     {1.0, {1, 1, 1, 1}}}});
    s.push_back(SetTransferFunction{
        13, TfDomain::Data, {{-1000, {0, 0, 0, 0}}, {3071.5, {1, 1, 1, 0.75}}}});
    s.push_back(
        SetMethod{14, "phong", {{"shininess", 20}, {"tint", {1, 0.5, 0}}, {"mode", "mip"}}});
    s.push_back(SetViewport{15, 1920, 1080});
    s.push_back(SetQuality{16, 0.25, 2.0, Encoding::Png, 95});
    s.push_back(RequestStill{17});
    s.push_back(Screenshot{18});
    s.push_back(Screenshot{18, true});
    s.push_back(Pick{19, 640, 360});
    s.push_back(GetStats{20});
    s.push_back(FrameAck{21, 99});
    s.push_back(JoinSession{22, "session-42", SessionRole::Viewer});
    s.push_back(CancelTask{23, 5});
    s.push_back(ClientBye{24, "user closed window"});
    s.push_back(AddMesh{25,
                        "screw",
                        "demo:implant",
                        {2, 0, 0, 1.5, 0, 2, 0, -3, 0, 0, 40, 0.25, 0, 0, 0, 1},
                        {0.9, 0.8, 0.2},
                        0.75});
    s.push_back(
        AddMesh{26, "plate", "meshes/plate.stl", AddMesh{}.transform, AddMesh{}.color, 1.0});
    s.push_back(RemoveMesh{27, "screw"});
    s.push_back(CreateShare{31});
    s.push_back(RevokeShare{32, "0123456789abcdef0123456789abcdef"});
    s.push_back(SearchStudies{28, "orthanc", "DOE^J*", "PAT-0042", "CT", "20240101-20241231"});
    s.push_back(SearchStudies{29, "pacs.main", "", "", "", ""});
    s.push_back(OpenSeries{30, "orthanc", "1.2.826.0.1.3680043.2.1125.1", "1.2.840.10008.0.5"});
    s.push_back(ListPresets{33});
    // Slice views and measurements.
    s.push_back(Hello{33, 1, 1, "web", {"views"}});
    s.push_back(Pick{34, 10, 20, "axial"});
    s.push_back(FrameAck{35, 7, 2});
    s.push_back(FrameAck{36, 8, 0, 12.5});
    SetView oblique{36, "obl-1", SliceKind::Oblique};
    oblique.center = Vec3{1.5, -20, 33.25};
    oblique.normal = Vec3{0.2, 0.3, -1};
    oblique.up = Vec3{0, -1, 0};
    oblique.fov = 180.5;
    oblique.slabMm = 12.5;
    oblique.slabMode = SlabMode::Mip;
    oblique.window = 350;
    oblique.level = 40.5;
    oblique.interpolation = Interpolation::Nearest;
    oblique.width = 320;
    oblique.height = 200;
    oblique.link = false;
    s.push_back(oblique);
    s.push_back(SetView{37, "axial", SliceKind::Axial});
    s.push_back(RemoveView{38, "obl-1"});
    s.push_back(Measure{39,
                        MeasureKind::Distance,
                        {Vec3{1, 2, 3}, ViewPixel{"axial", 10.5, 20}},
                        std::nullopt,
                        Interpolation::Trilinear,
                        "d1"});
    s.push_back(Measure{40,
                        MeasureKind::Angle,
                        {Vec3{1, 0, 0}, Vec3{0, 0, 0}, Vec3{0, 1, 0}},
                        std::nullopt,
                        Interpolation::Trilinear,
                        ""});
    s.push_back(Measure{
        41, MeasureKind::Value, {Vec3{4, 5, 6}}, std::nullopt, Interpolation::Nearest, "v"});
    s.push_back(Measure{
        42,
        MeasureKind::Region,
        {},
        MeasureRegion{RegionShape::Sphere, {1, 2, 3}, 7.5, {}, std::nullopt, false, std::nullopt},
        Interpolation::Trilinear,
        "r1"});
    s.push_back(
        Measure{43,
                MeasureKind::Region,
                {},
                MeasureRegion{RegionShape::Box,
                              {0, 0, 0},
                              0,
                              {5, 6, 7},
                              std::array<Vec3, 3>{Vec3{1, 1, 0}, Vec3{-1, 1, 0}, Vec3{0, 0, 1}},
                              false,
                              std::nullopt},
                Interpolation::Trilinear,
                "box"});
    // A box drawn on a slice view: two corner pixels and a depth.
    MeasureRegion drawn;
    drawn.shape = RegionShape::Box;
    drawn.fromPoints = true;
    drawn.depthMm = 2.5;
    s.push_back(Measure{44,
                        MeasureKind::Region,
                        {ViewPixel{"axial", 10, 20}, ViewPixel{"axial", 30.5, 41}},
                        drawn,
                        Interpolation::Trilinear,
                        "b2"});
    MeasureRegion sphere;
    sphere.shape = RegionShape::Sphere;
    sphere.fromPoints = true;
    s.push_back(Measure{45,
                        MeasureKind::Region,
                        {ViewPixel{"coronal", 10, 20}, Vec3{1, 2, 3}},
                        sphere,
                        Interpolation::Trilinear,
                        "s2"});
    s.push_back(SetOverlays{46, true});
    // Video: the encodings a client decodes, h264 frames, keyframe requests.
    s.push_back(Hello{47, 1, 1, "web", {}, {Encoding::H264, Encoding::Jpeg, Encoding::Png}});
    s.push_back(SetQuality{48, 1.0, 1.0, Encoding::H264, 80});
    s.push_back(RequestKeyframe{49});
    return s;
}

std::vector<ServerMessage> serverSamples() {
    std::vector<ServerMessage> s;
    Capabilities caps;
    caps.methods = sampleMethods();
    caps.encodings = {Encoding::Jpeg, Encoding::Png, Encoding::H264};
    caps.limits.maxViewport = 4096;
    caps.limits.maxPixels = 4096ull * 4096ull;
    caps.limits.idleTimeoutSeconds = 60;
    caps.features = {"upload", "shared_sessions", "pick"};
    s.push_back(Welcome{1, 1, "obscura-server 0.1", "session-42", true, caps});
    s.push_back(AuthOk{2, "alice"});
    DatasetInfo head{"ct-head",
                     "CT head",
                     {256, 256, 113},
                     "uint16",
                     "CT",
                     {0.5, 0.5, 2.0},
                     std::array<double, 2>{-1024, 3071},
                     std::nullopt};
    DatasetInfo blob{"blob", "Synthetic blob", {64, 64, 64}, "float32",
                     "",     {1, 1, 1},        std::nullopt, std::nullopt};
    s.push_back(Datasets{3, {head, blob}});
    s.push_back(Datasets{4, {}});
    DatasetInfo headOpened = head;
    headOpened.histogram = DatasetHistogram{{0, 5, 17, 2}, {-1024, 3071}};
    s.push_back(DatasetOpened{5, headOpened});
    s.push_back(UploadAccepted{6, 7, 1u << 19});
    s.push_back(UploadComplete{7, 7, blob});
    s.push_back(
        Progress{8, 3, 0.5, "computing gradients", std::nullopt, std::nullopt, std::nullopt});
    s.push_back(Progress{std::nullopt, 4, 1.0, "", std::nullopt, std::nullopt, std::nullopt});
    s.push_back(Progress{std::nullopt, 0, 0.25, "refining", 17, 64, 0.0125});
    s.push_back(ErrorMessage{9, ErrorCode::OutOfRange, "must be in [1, 179]", "fov"});
    s.push_back(ErrorMessage{std::nullopt, ErrorCode::Internal, "GPU lost", ""});
    s.push_back(PickResult{10, true, {0.1, -0.2, 0.3}, {12, 34, 56}, 1234.5});
    s.push_back(PickResult{11, false, {}, {}, 0});
    s.push_back(Stats{12, 59.9, 1000, 990, 10, 123456789, 8000, 2000, 1ull << 33, 3, std::nullopt,
                      std::nullopt, std::nullopt});
    s.push_back(Stats{12, 59.9, 1000, 990, 10, 123456789, 8000, 2000, 1ull << 33, 3,
                      SessionStats{150, 900, 4000, 9000, 500, 1200, 6000, 15000, 3000, 8000, 9500,
                                   77, 4, 1.25, std::nullopt},
                      std::nullopt, std::nullopt});
    // With the link estimate (docs/streaming.md "Adaptation").
    s.push_back(
        Stats{12, 30.0, 10, 10, 0, 5000, 30000, 1500, 0, 1,
              SessionStats{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 0, 0.5,
                           LinkStats{67.5, 40.25, 9851.5, 120.0, 150.0, 3, 0.85, 50, 2100, 4, 8.5}},
              std::nullopt, std::nullopt});
    // With a bricked volume drawn (docs/large-volumes.md "Statistics").
    s.push_back(Stats{12, 20.0, 40, 40, 0, 90000, 50000, 2000, 1ull << 30, 1, std::nullopt,
                      BrickStats{375ull * 64 * 64 * 64 * 2, 1200, 85.5, 0.96875, 0.75},
                      std::nullopt});
    // With the structure cache by kind (docs/large-volumes.md "GPU memory budget").
    s.push_back(Stats{12, 20.0, 40, 40, 0, 90000, 50000, 2000, 1ull << 30, 1, std::nullopt,
                      std::nullopt,
                      StructureStats{2048ull << 20,
                                     (1ull << 30) + (64ull << 20),
                                     {{"gradient", 1ull << 30}, {"scalar", 64ull << 20}},
                                     7,
                                     3,
                                     1}});
    s.push_back(SessionJoined{13, "session-42", SessionRole::Viewer, 2});
    s.push_back(ServerBye{"idle_timeout"});
    s.push_back(MeshAdded{25, "screw", 128});
    s.push_back(ShareCreated{28, "0123456789abcdef0123456789abcdef"});
    s.push_back(ShareRevoked{29, "0123456789abcdef0123456789abcdef", 1});
    s.push_back(ViewerEvent{ViewerChange::Left, 0});
    PacsStudy study{"1.2.826.0.1.3680043.2.1125.1",
                    "DOE^JANE",
                    "20240317",
                    "CT,SEG",
                    {{"1.2.826.0.1.3680043.2.1125.1.2", "CT", "Thorax 1mm", 240},
                     {"1.2.826.0.1.3680043.2.1125.1.3", "SEG", "", 0}}};
    s.push_back(Studies{26, {study, PacsStudy{"2.25.1", "", "", "", {}}}});
    s.push_back(Studies{27, {}});
    s.push_back(DatasetOpened{30, headOpened, "ct-bone"});
    s.push_back(
        DatasetOpened{31, headOpened, "", std::array<double, 9>{1, 0, 0, 0, 0, 1, 0, -1, 0}});
    TfPreset bone{"ct-bone-hu",
                  "CT bone (HU)",
                  "CT",
                  TfDomain::Data,
                  {{-1024, {0, 0, 0, 0}}, {200, {0.9, 0.8, 0.65, 0.35}}, {3071, {1, 1, 1, 0.95}}}};
    TfPreset ramp{
        "grey-ramp", "", "", TfDomain::Normalized, {{0, {0, 0, 0, 0}}, {1, {1, 1, 1, 1}}}};
    s.push_back(Presets{31, {bone, ramp}});
    s.push_back(Presets{32, {}});
    // Slice views and measurements.
    s.push_back(PickResult{30, true, {1.5, -2.5, 30}, {3, 4, 5}, -12.25, "axial"});
    ViewStateMessage view;
    view.seq = 31;
    view.view = "axial";
    view.viewId = 3;
    view.kind = SliceKind::Oblique;
    view.center = {1, 2, 3};
    view.normal = {0, 0.6, -0.8};
    view.up = {0, -0.8, -0.6};
    view.fov = 240.5;
    view.width = 320;
    view.height = 240;
    view.slabMm = 10;
    view.slabMode = SlabMode::MinIp;
    view.slabSamples = 11;
    view.window = 400;
    view.level = 40;
    view.link = false;
    view.labels = {"R", "L", "AS", "PI"};
    view.cube = {1, 0, 0, 0, -0.8, -0.6, 0, 0.6, -0.8};
    view.topLeft = {-120, -90, 10};
    view.stepX = {0.75, 0, 0};
    view.stepY = {0, 0.6, 0.45};
    view.referenceLines = {{"coronal", {0, 120.5}, {320, 120.5}}};
    s.push_back(view);
    s.push_back(ViewRemoved{32, "axial"});
    Measurement distance;
    distance.seq = 33;
    distance.id = "d1";
    distance.points = {{0, 0, 0}, {3, 4, 0}};
    distance.distanceMm = 5;
    s.push_back(distance);
    Measurement value;
    value.seq = 34;
    value.kind = MeasureKind::Value;
    value.points = {{1, 2, 3}};
    value.value = -1000;
    value.voxel = std::array<std::uint32_t, 3>{1, 2, 3};
    value.index = Vec3{1.25, 2, 3};
    value.unit = "HU";
    s.push_back(value);
    Measurement region;
    region.seq = 35;
    region.id = "r1";
    region.kind = MeasureKind::Region;
    region.count = 27;
    region.nonFinite = 0;
    region.mean = 40.5;
    region.min = -3;
    region.max = 90;
    region.stddev = 12.5;
    region.volumeMm3 = 27;
    region.unit = "HU";
    s.push_back(region);
    Measurement angle;
    angle.seq = 36;
    angle.kind = MeasureKind::Angle;
    angle.points = {{1, 0, 0}, {0, 0, 0}, {0, 1, 0}};
    angle.angleDegrees = 90;
    s.push_back(angle);
    return s;
}

}  // namespace obscura::protocol::test
