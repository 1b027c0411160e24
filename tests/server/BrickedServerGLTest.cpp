// Large datasets through a real obscura-server (issue 17,
// docs/large-volumes.md "In the server"): NRRD files above a small
// `bricked_threshold_mb` open bricked. They keep the physical box of their
// header (against the same file opened whole); their pyramid is built as a
// background job whose progress reaches the client that opened it, shared
// by a second client, cancellable; a damaged cache file is rebuilt with a
// warning.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ServerProcess.h"
#include "SessionTestSupport.h"
#include "TempConfig.h"
#include "UploadTestSupport.h"
#include "obscura/client/Client.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ReceivedFrame;
namespace p = protocol;
using test::SESSION_TIMEOUT;

constexpr int VIEW = 96;

class BrickedServerGLTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = std::filesystem::temp_directory_path() /
              ("obscura-bricked-server-" + std::to_string(::getpid()));
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir / "data");
    }
    void TearDown() override { std::filesystem::remove_all(dir); }

    // A uint16 NRRD with the given spacing; smooth values (a ramp plus a
    // slow wave), so a coarser pyramid level draws nearly the same image.
    struct Dims {
        int x, y, z;
    };
    struct Spacing {
        double x, y, z;
    };
    void writeNrrd(const std::string& name, Dims d, Spacing spacing) const {
        std::ofstream out(dir / "data" / name, std::ios::binary);
        out << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: " << d.x << ' ' << d.y << ' ' << d.z
            << "\nencoding: raw\nendian: little\nspace: left-posterior-superior\n"
            << "space directions: (" << spacing.x << ",0,0) (0," << spacing.y << ",0) (0,0,"
            << spacing.z << ")\nspace origin: (-30,12,100)\n\n";
        std::vector<char> slice(static_cast<std::size_t>(d.x) * d.y * 2);
        for (int z = 0; z < d.z; ++z) {
            for (int y = 0; y < d.y; ++y)
                for (int x = 0; x < d.x; ++x) {
                    const double f = static_cast<double>(x) / d.x + static_cast<double>(y) / d.y +
                                     static_cast<double>(z) / d.z;
                    const auto v = static_cast<std::uint16_t>(
                        200.0 + 1000.0 * f + 300.0 * std::sin(6.0 * static_cast<double>(z) / d.z));
                    const std::size_t i = (static_cast<std::size_t>(y) * d.x + x) * 2;
                    slice[i] = static_cast<char>(v & 0xff);
                    slice[i + 1] = static_cast<char>(v >> 8);
                }
            out.write(slice.data(), static_cast<std::streamsize>(slice.size()));
        }
    }

    // A server on the data directory; bricked above 1 MB unless `whole`.
    std::unique_ptr<test::ServerProcess> startServer(bool whole) {
        config = std::make_unique<test::TempConfig>(
            nlohmann::json{{"bricked_threshold_mb", whole ? 0 : 1},
                           {"pyramid_cache_dir", (dir / "pyramids").string()},
                           {"upload_dir", (dir / "uploads").string()}});
        auto server = std::make_unique<test::ServerProcess>(std::vector<std::string>{
            "--data", (dir / "data").string(), "--config", config->path()});
        EXPECT_TRUE(server->ok());
        return server;
    }

    std::vector<std::filesystem::path> cacheFiles(const std::string& extension,
                                                  const std::string& under = "pyramids") const {
        std::vector<std::filesystem::path> out;
        std::error_code ec;
        for (const auto& e : std::filesystem::recursive_directory_iterator(dir / under, ec))
            if (e.path().extension() == extension) out.push_back(e.path());
        return out;
    }

    std::filesystem::path dir;
    std::unique_ptr<test::TempConfig> config;
};

// What an open_dataset brought: task progress in order, then the dataset.
struct Opened {
    std::vector<p::Progress> progress;  // task_id != 0
    std::optional<p::DatasetOpened> dataset;
    std::optional<p::ErrorMessage> error;
};

Opened readOpen(Client& c, std::chrono::milliseconds timeout = SESSION_TIMEOUT,
                bool stopAtFirstProgress = false) {
    Opened seen;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = c.receive(100ms);
        if (!item) continue;
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
            c.send(p::FrameAck{0, frame->header.frameId});
            continue;
        }
        auto* m = std::get_if<p::ServerMessage>(&*item);
        if (!m) continue;
        if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId != 0) {
            seen.progress.push_back(*pr);
            if (stopAtFirstProgress || pr->message == "cancelled") return seen;
        } else if (auto* d = std::get_if<p::DatasetOpened>(m)) {
            seen.dataset = *d;
            return seen;
        } else if (auto* e = std::get_if<p::ErrorMessage>(m)) {
            seen.error = *e;
            return seen;
        }
    }
    return seen;
}

// Emission-absorption through a semi-transparent TF (every voxel shows, so
// the silhouette is the box), raw pixels, a VIEW^2 viewport, a fixed
// camera: the first final frame, or empty.
std::vector<std::uint8_t> finalFrame(Client& c) {
    p::SetMethod method;
    method.name = "emission-absorption";
    c.send(method);
    p::SetTransferFunction tf;
    tf.points = {{0.0, {1.0, 0.6, 0.2, 0.03}}, {1.0, {0.2, 0.6, 1.0, 0.06}}};
    c.send(tf);
    c.send(p::SetQuality{0, 1.0, 1.0, p::Encoding::Raw, 85});
    // The same camera for both loads, far enough to see the whole box.
    c.send(test::orbit(30.0, 20.0, 330.0));
    const std::uint32_t seq = c.send(p::SetViewport{0, VIEW, VIEW});
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline) {
        auto frame = test::nextAckedFrame(c);
        if (!frame) break;
        if ((frame->header.flags & p::FRAME_FINAL) && frame->header.inputSeq >= seq)
            return frame->payload;
    }
    return {};
}

// Pixels that differ from the top-left corner's (the background): their
// bounding box as x0, y0, x1, y1 (inclusive).
std::array<int, 4> silhouette(const std::vector<std::uint8_t>& rgba) {
    std::array<int, 4> box{VIEW, VIEW, -1, -1};
    for (int y = 0; y < VIEW; ++y)
        for (int x = 0; x < VIEW; ++x) {
            int diff = 0;
            for (int k = 0; k < 3; ++k)
                diff = std::max(diff, std::abs(int(rgba[(y * VIEW + x) * 4 + k]) - int(rgba[k])));
            if (diff <= 6) continue;
            box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x),
                   std::max(box[3], y)};
        }
    return box;
}

struct Shown {
    p::DatasetOpened dataset;
    std::vector<std::uint8_t> pixels;
    std::size_t progressMessages = 0;
};

Shown openAndDraw(const test::ServerProcess& server, const std::string& id) {
    Shown shown;
    auto c = test::connectTo(server);
    EXPECT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, id});
    Opened opened = readOpen(*c);
    EXPECT_TRUE(opened.dataset.has_value()) << (opened.error ? opened.error->message : "timeout");
    if (!opened.dataset) return shown;
    shown.dataset = *opened.dataset;
    shown.progressMessages = opened.progress.size();
    shown.pixels = finalFrame(*c);
    return shown;
}

TEST_F(BrickedServerGLTest, AnAnisotropicNrrdOpensBrickedWithTheBoxAndImageOfTheWholeLoad) {
    // 128x128x40 uint16 (1.3 MB, above the 1 MB threshold), voxels
    // 0.6 x 0.6 x 3 mm: a box 77 x 77 x 120 mm.
    writeNrrd("aniso.nrrd", {128, 128, 40}, {0.6, 0.6, 3.0});
    Shown whole, bricked;
    {
        auto server = startServer(/*whole=*/true);
        whole = openAndDraw(*server, "aniso.nrrd");
    }
    {
        auto server = startServer(/*whole=*/false);
        bricked = openAndDraw(*server, "aniso.nrrd");
    }
    ASSERT_EQ(whole.pixels.size(), std::size_t{VIEW} * VIEW * 4);
    ASSERT_EQ(bricked.pixels.size(), whole.pixels.size());
    EXPECT_EQ(whole.progressMessages, 0u);
    EXPECT_GT(bricked.progressMessages, 0u);  // it did open bricked
    const p::DatasetInfo& a = whole.dataset.dataset;
    const p::DatasetInfo& b = bricked.dataset.dataset;
    EXPECT_EQ(b.dims, a.dims);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(b.spacing[i], a.spacing[i], 1e-9) << i;
    EXPECT_NEAR(a.spacing[2], 3.0, 1e-9);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.modality, a.modality);
    ASSERT_TRUE(a.valueRange && b.valueRange);
    EXPECT_EQ(*b.valueRange, *a.valueRange);
    ASSERT_TRUE(whole.dataset.patientToWorld && bricked.dataset.patientToWorld);
    for (std::size_t i = 0; i < 9; ++i)
        EXPECT_NEAR((*bricked.dataset.patientToWorld)[i], (*whole.dataset.patientToWorld)[i], 1e-9);

    // The same box on screen (the silhouette within a pixel) and the same
    // image: mean difference at most 2 of 255 per channel, none above 40
    // (the bricked frame may draw a coarser level, whose box-filtered
    // voxels shift edges by a fraction of a pixel).
    if (const char* dump = std::getenv("OBSCURA_TEST_DUMP")) {
        for (const auto* shot : {&whole, &bricked}) {
            std::ofstream ppm(std::string(dump) + (shot == &whole ? "-whole.ppm" : "-bricked.ppm"));
            ppm << "P6 " << VIEW << ' ' << VIEW << " 255\n";
            for (std::size_t i = 0; i < shot->pixels.size(); ++i)
                if (i % 4 != 3) ppm.put(static_cast<char>(shot->pixels[i]));
        }
    }
    const auto boxA = silhouette(whole.pixels);
    const auto boxB = silhouette(bricked.pixels);
    EXPECT_GT(boxA[2] - boxA[0], VIEW / 4);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_LE(std::abs(boxB[i] - boxA[i]), 1) << i;
    double sum = 0.0;
    int worst = 0;
    for (std::size_t i = 0; i < whole.pixels.size(); ++i) {
        if (i % 4 == 3) continue;
        const int d = std::abs(int(whole.pixels[i]) - int(bricked.pixels[i]));
        sum += d;
        worst = std::max(worst, d);
    }
    const double mean = sum / (static_cast<double>(VIEW) * VIEW * 3);
    EXPECT_LE(mean, 2.0);
    EXPECT_LE(worst, 40);
    std::printf("silhouette whole %d %d %d %d, bricked %d %d %d %d; difference mean %.3f max %d\n",
                boxA[0], boxA[1], boxA[2], boxA[3], boxB[0], boxB[1], boxB[2], boxB[3], mean,
                worst);
}

// The idle still of a bricked volume is refined like any ray-cast still
// (set_quality still_passes, default 4), once its paging has converged:
// the frames that page bricks in come first, then the still's passes, the
// last the mean of four (progress samples 1, 2, 3, 4). Before, the
// converged paging frame was final: one pass, with the one-pass speckle.
TEST_F(BrickedServerGLTest, ABrickedStillIsRefinedOnceItsBricksAreIn) {
    writeNrrd("aniso.nrrd", {128, 128, 40}, {0.6, 0.6, 3.0});
    auto server = startServer(/*whole=*/false);
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "aniso.nrrd"});
    ASSERT_TRUE(readOpen(*c).dataset) << "the dataset did not open";
    // Motion frames at a quarter of the size draw a coarser level, so the
    // still first pages in the finer bricks.
    c->send(p::SetQuality{0, 0.25, 1.0, p::Encoding::Raw, 85});
    c->send(p::SetViewport{0, VIEW, VIEW});
    const std::uint32_t seq = c->send(test::orbit(30.0, 20.0, 330.0));
    struct Pass {
        p::FrameHeader header;
        std::uint64_t samples = 0;
        std::vector<std::uint8_t> pixels;
    };
    std::vector<Pass> passes;
    std::map<std::uint32_t, std::uint64_t> samples;  // by frame id
    const auto deadline = std::chrono::steady_clock::now() + SESSION_TIMEOUT;
    while (std::chrono::steady_clock::now() < deadline &&
           (passes.empty() || !(passes.back().header.flags & p::FRAME_FINAL))) {
        auto item = c->receive(100ms);
        if (!item) continue;
        if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->frameId)
                samples[*pr->frameId] = pr->samples.value_or(0);
            continue;
        }
        auto* f = std::get_if<ReceivedFrame>(&*item);
        if (!f) continue;
        c->send(p::FrameAck{0, f->header.frameId});
        if (f->header.inputSeq >= seq && (f->header.flags & p::FRAME_PROGRESSIVE))
            passes.push_back({f->header, samples[f->header.frameId], f->payload});
    }
    // Usually one or two paging frames first (the finer bricks are asked
    // for by the still's first frame), none where the loader was quick.
    ASSERT_GE(passes.size(), 4u) << "no refined still";
    ASSERT_TRUE(passes.back().header.flags & p::FRAME_FINAL);
    EXPECT_EQ(passes.back().header.passCount, passes.size());
    const std::size_t first = passes.size() - 4;  // the still's pass 0
    for (std::size_t i = 0; i < 4; ++i)
        EXPECT_EQ(passes[first + i].samples, i + 1) << "the still's pass " << i;
    // The refinement moved the image: the mean differs from its first pass.
    const auto& mean = passes.back().pixels;
    const auto& one = passes[first].pixels;
    ASSERT_EQ(mean.size(), one.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < mean.size(); ++i) differ += mean[i] != one[i] ? 1 : 0;
    std::printf("%zu paging frames, then the still's 4; %zu of %zu channels changed by them\n",
                first, differ, mean.size());
    EXPECT_GT(differ, mean.size() / 100);
    EXPECT_EQ(server->stop(), 0);
}

TEST_F(BrickedServerGLTest, ThePyramidBuildsInTheBackgroundWithProgressSharedAndCancellable) {
    // 128x128x256 uint16 (8.4 MB): 5 slabs of level 0, more of the others.
    writeNrrd("big.nrrd", {128, 128, 256}, {0.8, 0.8, 1.0});
    writeNrrd("other.nrrd", {128, 128, 64}, {1.0, 1.0, 1.0});
    auto server = startServer(false);
    auto a = test::connectTo(*server);
    auto b = test::connectTo(*server);
    auto c = test::connectTo(*server);
    ASSERT_TRUE(a->handshake().ok() && b->handshake().ok() && c->handshake().ok());
    // a's build starts; b opens the same file meanwhile: one job; c's file
    // waits behind it (one build at a time) and c cancels it.
    const std::uint32_t seqA = a->send(p::OpenDataset{0, "big.nrrd"});
    Opened startedA = readOpen(*a, SESSION_TIMEOUT, /*stopAtFirstProgress=*/true);
    ASSERT_EQ(startedA.progress.size(), 1u);
    b->send(p::OpenDataset{0, "big.nrrd"});
    c->send(p::OpenDataset{0, "other.nrrd"});
    Opened first = readOpen(*c, SESSION_TIMEOUT, /*stopAtFirstProgress=*/true);
    ASSERT_EQ(first.progress.size(), 1u);
    EXPECT_NE(first.progress[0].taskId, startedA.progress[0].taskId);
    c->send(p::CancelTask{0, first.progress[0].taskId});

    Opened openedA = readOpen(*a);
    openedA.progress.insert(openedA.progress.begin(), startedA.progress[0]);
    Opened openedB = readOpen(*b);
    ASSERT_TRUE(openedA.dataset) << (openedA.error ? openedA.error->message : "timeout");
    ASSERT_TRUE(openedB.dataset) << (openedB.error ? openedB.error->message : "timeout");
    // Progress: one task, the open's seq, rising, some steps between 0 and
    // 1 with the bytes done, ending at 1 before dataset_opened.
    ASSERT_GE(openedA.progress.size(), 3u);
    int between = 0;
    for (std::size_t i = 0; i < openedA.progress.size(); ++i) {
        const p::Progress& pr = openedA.progress[i];
        EXPECT_EQ(pr.taskId, openedA.progress[0].taskId);
        EXPECT_EQ(pr.seq, seqA);
        if (i > 0) {
            EXPECT_GE(pr.fraction, openedA.progress[i - 1].fraction) << i;
        }
        if (pr.fraction > 0.0 && pr.fraction < 1.0) {
            ++between;
            if (pr.message.find("building") != std::string::npos) {
                EXPECT_NE(pr.message.find(" of 8.4 MB"), std::string::npos) << pr.message;
            }
        }
    }
    EXPECT_GE(between, 2);
    EXPECT_DOUBLE_EQ(openedA.progress.back().fraction, 1.0);
    EXPECT_EQ(openedA.progress.back().message, "pyramid: ready");
    // b waited on a's build.
    ASSERT_FALSE(openedB.progress.empty());
    EXPECT_EQ(openedB.progress.back().taskId, openedA.progress[0].taskId);
    EXPECT_EQ(openedA.dataset->dataset.dims, (std::array<std::uint32_t, 3>{128, 128, 256}));

    // Then frames.
    EXPECT_FALSE(finalFrame(*a).empty());
    EXPECT_TRUE(test::nextAckedFrame(*b).has_value());

    // c: a last progress "cancelled", no dataset; its session goes on.
    Opened cancelled = readOpen(*c, 10s);
    ASSERT_FALSE(cancelled.progress.empty());
    EXPECT_EQ(cancelled.progress.back().message, "cancelled");
    EXPECT_DOUBLE_EQ(cancelled.progress.back().fraction, 1.0);
    EXPECT_FALSE(cancelled.dataset);
    c->send(p::OpenDataset{0, "demo:phantom:32"});
    EXPECT_TRUE(readOpen(*c).dataset.has_value());
    // One pyramid built (the cancelled one never started), nothing partial.
    EXPECT_EQ(cacheFiles(".obpyr").size(), 1u);
    EXPECT_TRUE(cacheFiles(".part").empty());
}

// A viewer of a shared session watches its owner open a large file: the
// owner's pyramid progress reaches it too (no seq: it asked for nothing),
// from the build's steps to "pyramid: ready", and then the new frames.
TEST_F(BrickedServerGLTest, ViewersOfASharedSessionGetTheOwnersPyramidProgress) {
    writeNrrd("big.nrrd", {128, 128, 256}, {0.8, 0.8, 1.0});
    auto server = startServer(false);
    auto owner = test::connectTo(*server);
    ASSERT_TRUE(owner->handshake().ok());
    owner->send(p::OpenDataset{0, "demo:phantom:32"});
    ASSERT_TRUE(readOpen(*owner).dataset);
    const std::string token = test::shareToken(*owner);
    ASSERT_FALSE(token.empty());
    auto viewer = test::connectTo(*server);
    ASSERT_TRUE(viewer->handshake().ok());
    viewer->send(p::JoinSession{0, token, p::SessionRole::Viewer});
    ASSERT_TRUE(viewer->waitMessage("session_joined", SESSION_TIMEOUT));

    owner->send(p::OpenDataset{0, "big.nrrd"});
    const Opened opened = readOpen(*owner);
    ASSERT_TRUE(opened.dataset) << (opened.error ? opened.error->message : "timeout");
    ASSERT_FALSE(opened.progress.empty());
    const std::uint32_t task = opened.progress.front().taskId;
    // The viewer's copies arrived before the owner's dataset_opened was
    // read; collect what is queued, acking frames on the way.
    std::vector<p::Progress> seen;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
        auto item = viewer->receive(100ms);
        if (!item) {
            if (!seen.empty() && seen.back().fraction == 1.0) break;
            continue;
        }
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) {
            viewer->send(p::FrameAck{0, frame->header.frameId});
            continue;
        }
        if (auto* m = std::get_if<p::ServerMessage>(&*item))
            if (auto* pr = std::get_if<p::Progress>(m); pr && pr->taskId == task)
                seen.push_back(*pr);
    }
    ASSERT_GE(seen.size(), 2u) << "the viewer got no copy of the owner's pyramid progress";
    for (const p::Progress& pr : seen) {
        EXPECT_FALSE(pr.seq.has_value()) << "a viewer's copy answers nothing";
        EXPECT_EQ(pr.message.rfind("pyramid: ", 0), 0u) << pr.message;
    }
    EXPECT_DOUBLE_EQ(seen.back().fraction, 1.0);
    EXPECT_EQ(seen.back().message, "pyramid: ready");
}

// An upload above the threshold is a large volume too: upload_complete
// describes it from its header (no whole load), open_dataset builds its
// pyramid in the background with progress, inside the upload's own
// directory (so it goes with the upload), and it renders.
TEST_F(BrickedServerGLTest, AnUploadAboveTheThresholdOpensBricked) {
    writeNrrd("up.nrrd", {128, 128, 64}, {0.7, 0.7, 2.5});  // 2 MB
    std::ifstream in(dir / "data" / "up.nrrd", std::ios::binary);
    const std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
    std::filesystem::remove(dir / "data" / "up.nrrd");
    auto server = startServer(false);
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    test::Uploader up(*c);
    up.sendJson(p::UploadBegin{0, "big-ct", "up.nrrd", file.size(), test::sha256Of(file)});
    auto accepted = c->waitMessage("upload_accepted", SESSION_TIMEOUT);
    ASSERT_TRUE(accepted);
    const auto& a = std::get<p::UploadAccepted>(*accepted);
    up.sendFile(a.uploadId, file, a.maxChunkBytes);
    up.sendJson(p::UploadEnd{0, a.uploadId});
    auto complete = c->waitMessage("upload_complete", SESSION_TIMEOUT);
    ASSERT_TRUE(complete) << "no upload_complete";
    const p::DatasetInfo& described = std::get<p::UploadComplete>(*complete).dataset;
    EXPECT_EQ(described.dims, (std::array<std::uint32_t, 3>{128, 128, 64}));
    EXPECT_NEAR(described.spacing[2], 2.5, 1e-9);
    EXPECT_TRUE(cacheFiles(".obpyr", "uploads").empty()) << "built before anyone opened it";

    c->send(p::OpenDataset{0, "upload:big-ct"});
    const Opened opened = readOpen(*c);
    ASSERT_TRUE(opened.dataset) << (opened.error ? opened.error->message : "timeout");
    ASSERT_FALSE(opened.progress.empty()) << "opened whole, not bricked";
    EXPECT_EQ(opened.progress.back().message, "pyramid: ready");
    EXPECT_EQ(opened.dataset->dataset.dims, (std::array<std::uint32_t, 3>{128, 128, 64}));
    EXPECT_FALSE(finalFrame(*c).empty());
    EXPECT_EQ(cacheFiles(".obpyr", "uploads").size(), 1u);
    EXPECT_TRUE(cacheFiles(".obpyr").empty()) << "an upload's pyramid in the shared cache";
    // The owner leaves: its upload goes, and its pyramid with it.
    c.reset();
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (!cacheFiles(".obpyr", "uploads").empty() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(100ms);
    EXPECT_TRUE(cacheFiles(".obpyr", "uploads").empty());
}

TEST_F(BrickedServerGLTest, AClientLeavingMidBuildStopsItAndOthersAreServed) {
    writeNrrd("big.nrrd", {128, 128, 256}, {0.8, 0.8, 1.0});
    auto server = startServer(false);
    {
        auto a = test::connectTo(*server);
        ASSERT_TRUE(a->handshake().ok());
        a->send(p::OpenDataset{0, "big.nrrd"});
        ASSERT_EQ(readOpen(*a, SESSION_TIMEOUT, /*stopAtFirstProgress=*/true).progress.size(), 1u);
    }  // gone mid-build: nobody waits, the job stops
    auto b = test::openSmallPhantom(*server);
    EXPECT_TRUE(test::nextAckedFrame(*b).has_value());
    // The build was cancelled: no pyramid, nothing partial, and the file
    // builds again for the next client.
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!cacheFiles(".part").empty() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(50ms);
    EXPECT_TRUE(cacheFiles(".part").empty());
    EXPECT_TRUE(cacheFiles(".obpyr").empty());
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "big.nrrd"});
    Opened opened = readOpen(*c);
    ASSERT_TRUE(opened.dataset) << (opened.error ? opened.error->message : "timeout");
    EXPECT_EQ(cacheFiles(".obpyr").size(), 1u);
}

// get_stats's `bricks` and its /metrics lines, the value after `name `.
double metricValue(const std::string& body, const std::string& name) {
    const auto at = body.find("\n" + name + " ");
    if (at == std::string::npos) return -1.0;
    return std::stod(body.substr(at + name.size() + 2));
}

std::optional<p::Stats> stats(Client& c) {
    c.send(p::GetStats{});
    auto reply = c.waitMessage("stats", SESSION_TIMEOUT);
    if (!reply) return std::nullopt;
    return std::get<p::Stats>(*reply);
}

TEST_F(BrickedServerGLTest, GetStatsAndMetricsReportTheBrickStream) {
    writeNrrd("aniso.nrrd", {128, 128, 40}, {0.6, 0.6, 3.0});
    {
        // Nothing bricked drawn: no `bricks`.
        auto server = startServer(true);
        auto c = test::connectTo(*server);
        ASSERT_TRUE(c->handshake().ok());
        c->send(p::OpenDataset{0, "aniso.nrrd"});
        ASSERT_TRUE(readOpen(*c).dataset);
        ASSERT_FALSE(finalFrame(*c).empty());
        auto s = stats(*c);
        ASSERT_TRUE(s);
        EXPECT_FALSE(s->bricks.has_value());
    }
    auto server = startServer(false);
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "aniso.nrrd"});
    ASSERT_TRUE(readOpen(*c).dataset);
    ASSERT_FALSE(finalFrame(*c).empty());
    auto s = stats(*c);
    ASSERT_TRUE(s && s->bricks);
    const p::BrickStats& b = *s->bricks;
    // 64^3 uint16 bricks: whole ones resident, some streamed (the
    // coarsest level is uploaded with the pool, the rest on demand), the
    // final frame's lookups all resident.
    const std::uint64_t brickBytes = 64 * 64 * 64 * 2;
    EXPECT_GT(b.residentBytes, 0u);
    EXPECT_EQ(b.residentBytes % brickBytes, 0u);
    EXPECT_GE(b.streamedTotal, 1u);
    EXPECT_GT(b.streamedPerSecond, 0.0);
    EXPECT_LE(b.streamedPerSecond, static_cast<double>(b.streamedTotal) / 5.0 + 1e-9);
    EXPECT_GT(b.hitRate, 0.0);
    EXPECT_LE(b.hitRate, 1.0);
    EXPECT_GT(b.cpuCacheHitRate + 1.0, 1.0 - 1e-12);  // in [0, 1]
    EXPECT_LE(b.cpuCacheHitRate, 1.0);
    const auto metrics = test::httpGet(server->port(), "/metrics");
    ASSERT_EQ(metrics.status, 200);
    EXPECT_EQ(metricValue(metrics.body, "obscura_brick_resident_bytes"),
              static_cast<double>(b.residentBytes));
    EXPECT_EQ(metricValue(metrics.body, "obscura_bricks_streamed_total"),
              static_cast<double>(b.streamedTotal));
    EXPECT_GT(metricValue(metrics.body, "obscura_brick_lookups_total{result=\"hit\"}"), 0.0);
    EXPECT_GE(metricValue(metrics.body, "obscura_brick_cache_reads_total{result=\"miss\"}"), 1.0);
}

TEST_F(BrickedServerGLTest, ADamagedCacheFileIsRebuiltWithAWarning) {
    writeNrrd("aniso.nrrd", {128, 128, 40}, {0.6, 0.6, 3.0});
    std::uintmax_t builtBytes = 0;
    {
        auto server = startServer(false);
        EXPECT_FALSE(openAndDraw(*server, "aniso.nrrd").pixels.empty());
        ASSERT_EQ(cacheFiles(".obpyr").size(), 1u);
        builtBytes = std::filesystem::file_size(cacheFiles(".obpyr")[0]);
    }
    {
        // Intact: opened from the cache, no rebuild.
        auto server = startServer(false);
        auto c = test::connectTo(*server);
        ASSERT_TRUE(c->handshake().ok());
        c->send(p::OpenDataset{0, "aniso.nrrd"});
        Opened opened = readOpen(*c);
        ASSERT_TRUE(opened.dataset);
        ASSERT_FALSE(opened.progress.empty());
        EXPECT_EQ(opened.progress.back().message, "pyramid: ready");
        for (const auto& pr : opened.progress)
            EXPECT_EQ(pr.message.find("building"), std::string::npos) << pr.message;
    }
    // Bytes in the middle of the data overwritten.
    {
        std::fstream f(cacheFiles(".obpyr")[0], std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(builtBytes / 2));
        const std::string junk(64, '\x5a');
        f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
    }
    auto server = startServer(false);
    auto c = test::connectTo(*server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::OpenDataset{0, "aniso.nrrd"});
    Opened opened = readOpen(*c);
    ASSERT_TRUE(opened.dataset) << (opened.error ? opened.error->message : "timeout");
    ASSERT_FALSE(opened.progress.empty());
    const std::string& last = opened.progress.back().message;
    EXPECT_NE(last.find("rebuilt"), std::string::npos) << last;
    EXPECT_NE(last.find("damaged"), std::string::npos) << last;
    EXPECT_FALSE(finalFrame(*c).empty());
    EXPECT_EQ(std::filesystem::file_size(cacheFiles(".obpyr")[0]), builtBytes);
}

// A measurement, not a test (not registered with ctest): the time from
// open_dataset to the first frame and to the first converged frame, through
// the server, of the NRRD named by OBSCURA_LARGE_VOLUME (its own directory,
// docs/large-volumes.md "Through the server"), with the GPU budget of
// OBSCURA_LARGE_BUDGET_MB (default 2048). A first server builds or checks
// the pyramid; a fresh one is measured, so the catalog holds nothing.
TEST(BrickedServerBenchmark, TimeToFirstFrameAndFullDetail) {
    const char* volume = std::getenv("OBSCURA_LARGE_VOLUME");
    if (volume == nullptr) GTEST_SKIP() << "set OBSCURA_LARGE_VOLUME to a large NRRD";
    const std::filesystem::path file(volume);
    const char* budget = std::getenv("OBSCURA_LARGE_BUDGET_MB");
    test::TempConfig config(
        nlohmann::json{{"gpu_memory_budget_mb", budget ? std::stoi(budget) : 2048},
                       {"pyramid_cache_dir", (file.parent_path() / "pyramids").string()}});
    const std::vector<std::string> args{"--data", file.parent_path().string(), "--config",
                                        config.path()};
    const std::string id = file.filename().string();
    {
        test::ServerProcess server(args);
        ASSERT_TRUE(server.ok());
        auto c = test::connectTo(server);
        ASSERT_TRUE(c->handshake().ok());
        c->send(p::OpenDataset{0, id});
        ASSERT_TRUE(readOpen(*c, 600s).dataset);
    }
    test::ServerProcess server(args);
    ASSERT_TRUE(server.ok());
    auto c = test::connectTo(server);
    ASSERT_TRUE(c->handshake().ok());
    c->send(p::SetViewport{0, 512, 512});
    c->send(p::SetQuality{0, 1.0, 1.0, p::Encoding::Jpeg, 85});
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    c->send(p::OpenDataset{0, id});
    Opened opened = readOpen(*c, 600s);
    ASSERT_TRUE(opened.dataset);
    const auto seconds = [&] {
        return std::chrono::duration<double>(Clock::now() - start).count();
    };
    const double openedAt = seconds();
    double firstAt = -1.0, convergedAt = -1.0;
    int frames = 0;
    while (seconds() < 600.0) {
        auto frame = test::nextAckedFrame(*c, 120s);
        if (!frame) break;
        ++frames;
        if (firstAt < 0.0) firstAt = seconds();
        if (frame->header.flags & p::FRAME_FINAL) {
            convergedAt = seconds();
            break;
        }
    }
    std::printf(
        "open_dataset -> dataset_opened %.2f s, -> first frame %.2f s, -> converged "
        "frame %.2f s (%d frames); progress messages %zu\n",
        openedAt, firstAt, convergedAt, frames, opened.progress.size());
    EXPECT_GT(convergedAt, 0.0);
}

}  // namespace
}  // namespace obscura
