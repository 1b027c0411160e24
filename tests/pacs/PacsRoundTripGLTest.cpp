// PACS end to end (docs/pacs.md): a generated CT series stored in a real
// Orthanc, searched and opened through a real obscura-server child over the
// protocol, rendered, and its spacing, orientation and Hounsfield scaling
// checked against what was stored; over DICOMweb and over DIMSE. A hostile
// DICOMweb peer covers cancel, truncated and oversized answers. Exits 77
// (skipped) when Orthanc is not installed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../server/SessionTestSupport.h"
#include "HostileDicomWeb.h"
#include "OrthancProcess.h"
#include "SyntheticCtSeries.h"

namespace obscura::test {
namespace {

constexpr const char* SCU_AET = "OBSCURA";

// A temporary directory removed at the end of the test.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        path = std::filesystem::temp_directory_path() /
               ("obscura-pacs-test-" + std::to_string(::getpid()) + "-" +
                std::to_string(reinterpret_cast<std::uintptr_t>(this)));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

// Server config with the given pacs nodes; the cache is <dir>/uploads/pacs.
// `extra` adds keys.
std::vector<std::string> serverArgs(const TempDir& dir, const nlohmann::json& nodes,
                                    std::uint64_t maxResponseBytes = 64ull << 20,
                                    const nlohmann::json& extra = nlohmann::json::object()) {
    nlohmann::json config = {
        {"upload_dir", (dir.path / "uploads").string()},
        // A braced list of one node arrives as that node, not an array.
        {"pacs", nodes.is_array() ? nodes : nlohmann::json::array({nodes})},
        {"pacs_limits", {{"timeout_s", 20}, {"max_response_bytes", maxResponseBytes}}}};
    config.update(extra);
    const auto file = dir.path / "server.json";
    std::ofstream(file) << config.dump(2);
    return {"--config", file.string()};
}

nlohmann::json dicomwebNode(const std::string& name, std::uint16_t port) {
    return {{"name", name},
            {"dicomweb", "http://127.0.0.1:" + std::to_string(port) + "/dicom-web"}};
}

nlohmann::json dimseNode(const std::string& name, const OrthancProcess& orthanc) {
    return {{"name", name},
            {"dimse",
             {{"host", "127.0.0.1"},
              {"port", orthanc.dicomPort()},
              {"called_ae", orthanc.aet()},
              {"calling_ae", SCU_AET}}}};
}

// Everything the server answered to one open_series.
struct SeriesReply {
    std::vector<protocol::Progress> progress;
    std::optional<protocol::DatasetOpened> opened;
    std::optional<protocol::ErrorMessage> error;
    bool cancelled() const { return !progress.empty() && progress.back().message == "cancelled"; }
};

// Reads until dataset_opened, an error or a "cancelled" progress;
// `onProgress` may act (cancel) on each progress message.
SeriesReply awaitSeries(client::Client& c, std::uint32_t seq,
                        const std::function<void(const protocol::Progress&)>& onProgress = {}) {
    SeriesReply reply;
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(200ms);
        if (!item) continue;
        if (auto* frame = std::get_if<client::ReceivedFrame>(&*item)) {
            c.send(protocol::FrameAck{0, frame->header.frameId});
            continue;
        }
        auto* m = std::get_if<protocol::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* p = std::get_if<protocol::Progress>(m); p && p->seq == seq) {
            reply.progress.push_back(*p);
            if (reply.cancelled()) return reply;
            if (onProgress) onProgress(*p);
        } else if (auto* o = std::get_if<protocol::DatasetOpened>(m); o && o->seq == seq) {
            reply.opened = *o;
            return reply;
        } else if (auto* e = std::get_if<protocol::ErrorMessage>(m); e && e->seq == seq) {
            reply.error = *e;
            return reply;
        }
    }
    ADD_FAILURE() << "no answer to open_series within " << SESSION_TIMEOUT.count() << " s";
    return reply;
}

std::optional<protocol::Studies> search(client::Client& c, protocol::SearchStudies query) {
    const std::uint32_t seq = c.send(query);
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(200ms);
        if (!item) continue;
        auto* m = std::get_if<protocol::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* s = std::get_if<protocol::Studies>(m); s && s->seq == seq) return *s;
        if (auto* e = std::get_if<protocol::ErrorMessage>(m); e && e->seq == seq) {
            ADD_FAILURE() << "search_studies: " << protocol::toString(e->code) << ": "
                          << e->message;
            return std::nullopt;
        }
    }
    ADD_FAILURE() << "no studies within the timeout";
    return std::nullopt;
}

// Two series of one study in Orthanc: axial and oblique.
struct StoredStudy {
    CtSeriesSpec axial;
    CtSeriesSpec oblique;
};

StoredStudy storeStudy(const OrthancProcess& orthanc) {
    StoredStudy study;
    study.axial.studyUid = newUid();
    study.axial.seriesUid = newUid();
    study.axial.description = "axial";
    study.oblique = study.axial;
    study.oblique.seriesUid = newUid();
    study.oblique.description = "oblique";
    makeOblique(study.oblique);
    for (const CtSeriesSpec* spec : {&study.axial, &study.oblique})
        for (const std::string& file : writeCtSeries(*spec))
            EXPECT_EQ(orthanc.store(file), 200) << orthanc.log();
    return study;
}

// The block's centre in the server's world frame: the volume's local frame
// (index axes scaled by spacing, centred) through the patient directions,
// then LPS to world (Scene::volumeToWorld: x, z, -y).
glm::dvec3 worldOf(const CtSeriesSpec& s, glm::dvec3 local) {
    const glm::dvec3 normal = glm::normalize(glm::cross(s.rowDirection, s.columnDirection));
    const glm::dvec3 patient =
        local.x * s.rowDirection + local.y * s.columnDirection + local.z * normal;
    return {patient.x, patient.z, -patient.y};
}

glm::dvec3 blockCentreLocal(const CtSeriesSpec& s) {
    const glm::dvec3 spacing(s.columnSpacing, s.rowSpacing, s.sliceSpacing);
    const glm::dvec3 dims(s.columns, s.rows, s.slices);
    return (glm::dvec3(s.blockLo + s.blockHi) * 0.5) * spacing - dims * spacing * 0.5;
}

void expectGeometryAndHounsfield(const protocol::DatasetInfo& info, const CtSeriesSpec& s) {
    EXPECT_EQ(info.dims, (std::array<std::uint32_t, 3>{32, 24, 8}));
    EXPECT_EQ(info.modality, "CT");
    // x is the column spacing (PixelSpacing[1]), y the row spacing.
    EXPECT_NEAR(info.spacing[0], s.columnSpacing, 1e-4);
    EXPECT_NEAR(info.spacing[1], s.rowSpacing, 1e-4);
    EXPECT_NEAR(info.spacing[2], s.sliceSpacing, 1e-4);
    ASSERT_TRUE(info.valueRange.has_value());
    EXPECT_DOUBLE_EQ((*info.valueRange)[0], AIR_HU);
    EXPECT_DOUBLE_EQ((*info.valueRange)[1], BONE_HU);
    // Every voxel in HU: the block fills the top bin, air the bottom one.
    ASSERT_TRUE(info.histogram.has_value());
    const glm::ivec3 block = s.blockHi - s.blockLo;
    const std::uint64_t boneVoxels = static_cast<std::uint64_t>(block.x * block.y * block.z);
    EXPECT_EQ(info.histogram->bins.back(), boneVoxels);
    EXPECT_EQ(info.histogram->bins.front(), 32u * 24u * 8u - boneVoxels);
}

// Aims the camera at the block's centre as the stored geometry places it and
// picks the centre pixel: only a correctly oriented volume puts the block
// there.
void expectPickFindsTheBlock(client::Client& c, const CtSeriesSpec& s) {
    c.send(protocol::SetViewport{0, 65, 65});
    c.send(protocol::SetTransferFunction{
        0,
        protocol::TfDomain::Data,
        {{AIR_HU, {0, 0, 0, 0}}, {0, {0, 0, 0, 0}}, {BONE_HU, {1, 1, 1, 1}}}});
    const glm::dvec3 target = worldOf(s, blockCentreLocal(s));
    const glm::dvec3 view = worldOf(s, {0, 0, 1});  // along the slice normal
    const glm::dvec3 up = worldOf(s, {0, 1, 0});
    const glm::dvec3 eye = target - view * 150.0;
    protocol::SetCamera camera;
    camera.pose =
        protocol::LookAt{{eye.x, eye.y, eye.z}, {target.x, target.y, target.z}, {up.x, up.y, up.z}};
    camera.fov = 20;
    c.send(camera);
    const std::uint32_t seq = c.send(protocol::Pick{0, 32, 32});
    auto reply = c.waitMessage("pick_result", SESSION_TIMEOUT);
    ASSERT_TRUE(reply.has_value());
    const auto& pick = std::get<protocol::PickResult>(*reply);
    EXPECT_EQ(pick.seq, seq);
    ASSERT_TRUE(pick.hit) << "the ray aimed at the block missed it: orientation is off";
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(static_cast<int>(pick.voxel[a]), s.blockLo[a] - 1) << "axis " << a;
        EXPECT_LE(static_cast<int>(pick.voxel[a]), s.blockHi[a]) << "axis " << a;
    }
    const glm::dvec3 hit(pick.position[0], pick.position[1], pick.position[2]);
    // The ray enters the block's near face, half the block depth before its centre.
    const double halfDepth = 0.5 * (s.blockHi.z - s.blockLo.z) * s.sliceSpacing;
    EXPECT_NEAR(glm::length(hit - target), halfDepth, 1.0);
}

class PacsRoundTripGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(orthanc.ok()) << "Orthanc did not start:\n" << orthanc.log();
        study = storeStudy(orthanc);
    }
    OrthancProcess orthanc{SCU_AET};
    StoredStudy study;
    TempDir dir;
};

TEST_F(PacsRoundTripGLTest, DicomWebSearchOpenRenderKeepsGeometryAndHounsfield) {
    ServerProcess server(serverArgs(dir, {dicomwebNode("orthanc", orthanc.httpPort())}));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    auto welcome = c->handshake();
    ASSERT_TRUE(welcome.ok());
    const auto& features = welcome->capabilities.features;
    EXPECT_NE(std::find(features.begin(), features.end(), "pacs"), features.end());
    EXPECT_NE(std::find(features.begin(), features.end(), "pacs:orthanc"), features.end());

    auto found =
        search(*c, protocol::SearchStudies{0, "orthanc", "PACS^T*", "OBS-0001", "CT", "20240101-"});
    ASSERT_TRUE(found.has_value());
    ASSERT_EQ(found->studies.size(), 1u);
    const protocol::PacsStudy& s = found->studies[0];
    EXPECT_EQ(s.studyUid, study.axial.studyUid);
    EXPECT_EQ(s.patientName, "PACS^TEST");
    EXPECT_EQ(s.studyDate, "20240317");
    EXPECT_EQ(s.modality, "CT");
    ASSERT_EQ(s.series.size(), 2u);
    for (const protocol::PacsSeries& x : s.series) {
        EXPECT_TRUE(x.seriesUid == study.axial.seriesUid || x.seriesUid == study.oblique.seriesUid);
        EXPECT_EQ(x.modality, "CT");
        EXPECT_EQ(x.instances, 8u);
    }
    // A filter that matches nothing finds nothing.
    auto none = search(*c, protocol::SearchStudies{0, "orthanc", "NOBODY*", "", "", ""});
    ASSERT_TRUE(none.has_value());
    EXPECT_TRUE(none->studies.empty());

    const std::uint32_t seq = c->send(
        protocol::OpenSeries{0, "orthanc", study.oblique.studyUid, study.oblique.seriesUid});
    const SeriesReply reply = awaitSeries(*c, seq);
    ASSERT_TRUE(reply.opened.has_value()) << (reply.error ? reply.error->message : "");
    ASSERT_FALSE(reply.progress.empty());
    EXPECT_EQ(reply.progress.back().fraction, 1.0);
    EXPECT_EQ(reply.progress.back().message, "retrieving 8/8");
    expectGeometryAndHounsfield(reply.opened->dataset, study.oblique);

    // It renders.
    c->send(protocol::SetViewport{0, 48, 40});
    auto frame = nextAckedFrame(*c);
    ASSERT_TRUE(frame.has_value());
    expectPickFindsTheBlock(*c, study.oblique);

    // The series is in the cache now: opening it again needs no retrieval.
    const std::uint32_t again = c->send(
        protocol::OpenSeries{0, "orthanc", study.oblique.studyUid, study.oblique.seriesUid});
    const SeriesReply cached = awaitSeries(*c, again);
    ASSERT_TRUE(cached.opened.has_value());
    EXPECT_EQ(cached.opened->dataset.spacing, reply.opened->dataset.spacing);
    std::size_t seriesDirs = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path / "uploads" / "pacs")) {
        EXPECT_EQ(entry.path().filename().string().find(".part-"), std::string::npos);
        ++seriesDirs;
    }
    EXPECT_EQ(seriesDirs, 1u);
}

TEST_F(PacsRoundTripGLTest, DimseFindAndGetKeepGeometryAndHounsfield) {
    ServerProcess server(serverArgs(dir, {dimseNode("orthanc-dimse", orthanc)}));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    auto found = search(*c, protocol::SearchStudies{0, "orthanc-dimse", "", "OBS-0001", "", ""});
    ASSERT_TRUE(found.has_value());
    ASSERT_EQ(found->studies.size(), 1u);
    EXPECT_EQ(found->studies[0].studyUid, study.axial.studyUid);
    EXPECT_EQ(found->studies[0].patientName, "PACS^TEST");
    ASSERT_EQ(found->studies[0].series.size(), 2u);
    EXPECT_EQ(found->studies[0].series[0].instances, 8u);

    for (const CtSeriesSpec* spec : {&study.axial, &study.oblique}) {
        const std::uint32_t seq =
            c->send(protocol::OpenSeries{0, "orthanc-dimse", spec->studyUid, spec->seriesUid});
        const SeriesReply reply = awaitSeries(*c, seq);
        ASSERT_TRUE(reply.opened.has_value()) << (reply.error ? reply.error->message : "") << "\n"
                                              << orthanc.log();
        EXPECT_EQ(reply.progress.back().message, "retrieving 8/8");
        expectGeometryAndHounsfield(reply.opened->dataset, *spec);
        expectPickFindsTheBlock(*c, *spec);
    }
}

TEST_F(PacsRoundTripGLTest, UnknownNodeAndSeriesAreNotFound) {
    ServerProcess server(serverArgs(dir, {dicomwebNode("orthanc", orthanc.httpPort())}));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(protocol::SearchStudies{0, "elsewhere", "", "", "", ""});
    auto e = nextError(*c);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code, protocol::ErrorCode::NotFound);
    EXPECT_EQ(e->field, "pacs");
    const std::uint32_t seq =
        c->send(protocol::OpenSeries{0, "orthanc", study.axial.studyUid, "1.2.3.4.5"});
    const SeriesReply reply = awaitSeries(*c, seq);
    ASSERT_TRUE(reply.error.has_value());
    EXPECT_EQ(reply.error->code, protocol::ErrorCode::NotFound);
}

// A series above bricked_threshold_mb opens bricked as a large file does
// (docs/large-volumes.md): its pyramid is built from the retrieved voxels,
// with progress, into the pyramid cache, and found there the next time; it
// keeps its geometry and Hounsfield units, and draws bricked.
TEST_F(PacsRoundTripGLTest, ASeriesOverTheBrickingThresholdOpensBricked) {
    // 128 x 128 x 40 int16: 1.25 MiB, over a 1 MiB threshold.
    CtSeriesSpec large = study.axial;
    large.seriesUid = newUid();
    large.description = "large";
    large.columns = 128;
    large.rows = 128;
    large.slices = 40;
    large.blockLo = {70, 30, 12};
    large.blockHi = {100, 50, 30};
    for (const std::string& file : writeCtSeries(large))
        ASSERT_EQ(orthanc.store(file), 200) << orthanc.log();
    const auto pyramids = dir.path / "pyramids";
    ServerProcess server(
        serverArgs(dir, {dicomwebNode("orthanc", orthanc.httpPort())}, 64ull << 20,
                   {{"bricked_threshold_mb", 1}, {"pyramid_cache_dir", pyramids.string()}}));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    const auto building = [](const SeriesReply& reply) {
        return std::count_if(reply.progress.begin(), reply.progress.end(), [](const auto& p) {
            return p.message.starts_with("pyramid: building the pyramid");
        });
    };
    const std::uint32_t seq =
        c->send(protocol::OpenSeries{0, "orthanc", large.studyUid, large.seriesUid});
    const SeriesReply reply = awaitSeries(*c, seq);
    ASSERT_TRUE(reply.opened.has_value()) << (reply.error ? reply.error->message : "");
    EXPECT_GE(building(reply), 1);
    const protocol::DatasetInfo& info = reply.opened->dataset;
    EXPECT_EQ(info.dims, (std::array<std::uint32_t, 3>{128, 128, 40}));
    EXPECT_EQ(info.modality, "CT");
    EXPECT_NEAR(info.spacing[0], large.columnSpacing, 1e-4);
    EXPECT_NEAR(info.spacing[2], large.sliceSpacing, 1e-4);
    ASSERT_TRUE(info.valueRange.has_value());
    EXPECT_DOUBLE_EQ((*info.valueRange)[0], AIR_HU);
    EXPECT_DOUBLE_EQ((*info.valueRange)[1], BONE_HU);
    std::size_t cacheFiles = 0;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(pyramids, ec))
        cacheFiles += entry.path().extension() == ".obpyr" ? 1 : 0;
    EXPECT_EQ(cacheFiles, 1u);

    // It draws bricked, where the stored geometry puts the block.
    c->send(protocol::SetViewport{0, 48, 40});
    ASSERT_TRUE(nextAckedFrame(*c).has_value());
    c->send(protocol::GetStats{});
    auto stats = c->waitMessage("stats", SESSION_TIMEOUT);
    ASSERT_TRUE(stats.has_value());
    EXPECT_TRUE(std::get<protocol::Stats>(*stats).bricks.has_value()) << "not drawn bricked";
    expectPickFindsTheBlock(*c, large);

    // Opened again, the pyramid comes from the cache.
    const std::uint32_t again =
        c->send(protocol::OpenSeries{0, "orthanc", large.studyUid, large.seriesUid});
    const SeriesReply cached = awaitSeries(*c, again);
    ASSERT_TRUE(cached.opened.has_value()) << (cached.error ? cached.error->message : "");
    EXPECT_EQ(building(cached), 0);
    EXPECT_EQ(cached.opened->dataset.dims, info.dims);
}

// --- A hostile DICOMweb peer --------------------------------------------------

class HostilePacsGLTest : public ::testing::Test {
  protected:
    HostilePacsGLTest() {
        CtSeriesSpec spec;
        spec.studyUid = HOSTILE_STUDY;
        spec.seriesUid = SLOW_SERIES;
        spec.slices = 1;
        instance = writeCtSeries(spec).front();
    }
    std::string instance;
    TempDir dir;
};

TEST_F(HostilePacsGLTest, CancelStopsARetrievalAndLeavesNothingBehind) {
    HostileDicomWeb peer(instance, 40, std::chrono::milliseconds(250));
    ServerProcess server(serverArgs(dir, {dicomwebNode("slow", peer.port())}));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    const std::uint32_t seq = c->send(protocol::OpenSeries{0, "slow", HOSTILE_STUDY, SLOW_SERIES});
    bool cancelSent = false;
    const SeriesReply reply = awaitSeries(*c, seq, [&](const protocol::Progress& p) {
        if (!cancelSent && p.fraction > 0.0) {
            c->send(protocol::CancelTask{0, p.taskId});
            cancelSent = true;
        }
    });
    EXPECT_TRUE(cancelSent);
    EXPECT_TRUE(reply.cancelled());
    EXPECT_FALSE(reply.opened.has_value());
    EXPECT_LT(peer.instanceRequests(), 10) << "the retrieval went on after cancel";
    std::size_t leftovers = 0;
    for ([[maybe_unused]] const auto& entry :
         std::filesystem::directory_iterator(dir.path / "uploads" / "pacs"))
        ++leftovers;
    EXPECT_EQ(leftovers, 0u);
    // The session goes on.
    c->send(protocol::GetStats{0});
    EXPECT_TRUE(c->waitMessage("stats", SESSION_TIMEOUT).has_value());
}

TEST_F(HostilePacsGLTest, MalformedAndOversizedAnswersGiveClearErrors) {
    HostileDicomWeb peer(instance, 3, std::chrono::milliseconds(0));
    ServerProcess server(serverArgs(dir, {dicomwebNode("hostile", peer.port())}, 1u << 20));
    ASSERT_TRUE(server.ok());
    auto c = connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    struct Case {
        const char* series;
        protocol::ErrorCode code;
        const char* says;
    };
    for (const Case& k :
         {Case{TRUNCATED_SERIES, protocol::ErrorCode::Internal, "multipart"},
          Case{OVERSIZED_SERIES, protocol::ErrorCode::TooLarge, "max_response_bytes"},
          Case{BAD_JSON_SERIES, protocol::ErrorCode::Internal, "JSON"}}) {
        const std::uint32_t seq =
            c->send(protocol::OpenSeries{0, "hostile", HOSTILE_STUDY, k.series});
        const SeriesReply reply = awaitSeries(*c, seq);
        ASSERT_TRUE(reply.error.has_value()) << k.series;
        EXPECT_EQ(reply.error->code, k.code) << k.series << ": " << reply.error->message << " ("
                                             << protocol::toString(reply.error->code) << ")";
        EXPECT_NE(reply.error->message.find(k.says), std::string::npos) << reply.error->message;
    }
    EXPECT_TRUE(server.running());
    c->send(protocol::GetStats{0});
    EXPECT_TRUE(c->waitMessage("stats", SESSION_TIMEOUT).has_value());
}

}  // namespace
}  // namespace obscura::test

int main(int argc, char** argv) {
    // Never pass silently without a PACS: ctest shows 77 as skipped. The
    // hostile-peer tests need no Orthanc.
    bool needsOrthanc = true;
    for (int i = 1; i < argc; ++i)
        if (std::string_view(argv[i]).starts_with("--gtest_filter=HostilePacsGLTest"))
            needsOrthanc = false;
    if (const std::string missing = obscura::test::orthancMissing();
        needsOrthanc && !missing.empty()) {
        std::printf("SKIP: %s is not installed\n", missing.c_str());
        return 77;
    }
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
