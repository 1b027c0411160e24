// list_presets against a real obscura-server: the server's presets are the
// one source every client draws on, each in set_tf's shape; the preset a
// dataset opens with (dataset_opened.preset) is exactly that preset; the
// first-view CT demo leads the catalog.
#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ServerFixture.h"
#include "obscura/client/Client.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;
using client::Client;
namespace p = protocol;

constexpr auto TIMEOUT = 60s;

class PresetsGLTest : public test::ServerFixture {
  protected:
    std::unique_ptr<Client> greeted() {
        auto c = std::make_unique<Client>();
        auto connected = c->connect("127.0.0.1", server->port());
        EXPECT_TRUE(connected.ok()) << (connected.ok() ? "" : connected.error());
        auto welcome = c->handshake();
        EXPECT_TRUE(welcome.ok());
        if (welcome.ok()) features = welcome->capabilities.features;
        return c;
    }

    std::vector<p::TfPreset> presets(Client& c) {
        c.send(p::ListPresets{});
        auto m = c.waitMessage("presets", TIMEOUT);
        EXPECT_TRUE(m.has_value());
        return m ? std::get<p::Presets>(*m).presets : std::vector<p::TfPreset>{};
    }

    p::DatasetOpened open(Client& c, const std::string& id) {
        c.send(p::OpenDataset{0, id});
        auto m = c.waitMessage("dataset_opened", TIMEOUT);
        EXPECT_TRUE(m.has_value()) << id;
        return m ? std::get<p::DatasetOpened>(*m) : p::DatasetOpened{};
    }

    // The checksum of a lossless screenshot of the session's state now.
    std::uint32_t screenshot(Client& c) {
        c.send(p::Screenshot{});
        const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
        while (std::chrono::steady_clock::now() < deadline) {
            auto f = c.waitFrame(TIMEOUT);
            if (!f) break;
            c.send(p::FrameAck{0, f->header.frameId});
            if (f->header.flags & p::FRAME_SCREENSHOT) return f->header.checksum;
        }
        ADD_FAILURE() << "no screenshot";
        return 0;
    }

    std::vector<std::string> features;
};

TEST_F(PresetsGLTest, ListPresetsAnswersEveryPresetInSetTfShape) {
    auto c = greeted();
    EXPECT_NE(std::find(features.begin(), features.end(), "presets"), features.end());
    const auto list = presets(*c);
    std::vector<std::string> names;
    for (const auto& preset : list) names.push_back(preset.name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"ct-skin-bone", "ct-bone", "ct-soft-tissue", "ct-lung",
                                        "mri-brain", "generic", "grey-ramp", "cornell"}));
    for (const auto& preset : list) {
        EXPECT_FALSE(preset.description.empty()) << preset.name;
        EXPECT_FALSE(preset.points.empty()) << preset.name;
    }
    const auto skin = std::find_if(list.begin(), list.end(),
                                   [](const p::TfPreset& x) { return x.name == "ct-skin-bone"; });
    ASSERT_NE(skin, list.end());
    EXPECT_EQ(skin->modality, "CT");
    EXPECT_EQ(skin->domain, p::TfDomain::Data);  // Hounsfield units
    EXPECT_EQ(skin->points.front().value, -1024.0);

    // Each one, sent back as set_tf, is taken: a frame reflects it.
    open(*c, "demo:phantom:16");
    c->send(p::SetViewport{0, 32, 32});
    for (const auto& preset : list) {
        const std::uint32_t seq = c->send(p::SetTransferFunction{0, preset.domain, preset.points});
        bool reflected = false;
        const auto deadline = std::chrono::steady_clock::now() + TIMEOUT;
        while (!reflected && std::chrono::steady_clock::now() < deadline) {
            auto f = c->waitFrame(TIMEOUT);
            ASSERT_TRUE(f) << preset.name << ": no frame (refused?)";
            c->send(p::FrameAck{0, f->header.frameId});
            reflected = f->header.inputSeq >= seq;
        }
        EXPECT_TRUE(reflected) << preset.name;
    }
}

// The dataset default (the server's choice on open) is the listed preset
// itself: a screenshot with it is bit-identical to one after sending that
// preset's transfer_function back.
TEST_F(PresetsGLTest, DatasetOpenedNamesItsPresetAndItIsTheListedOne) {
    auto c = greeted();
    const auto list = presets(*c);
    struct Case {
        const char* dataset;
        const char* preset;
    };
    for (const Case& k : {Case{"demo:chest-ct:32", "ct-skin-bone"},
                          Case{"demo:cornell:32", "cornell"}, Case{"demo:phantom:32", "generic"}}) {
        const p::DatasetOpened opened = open(*c, k.dataset);
        EXPECT_EQ(opened.preset, k.preset) << k.dataset;
        c->send(p::SetViewport{0, 48, 48});
        const std::uint32_t byDefault = screenshot(*c);
        const auto preset = std::find_if(list.begin(), list.end(),
                                         [&](const p::TfPreset& x) { return x.name == k.preset; });
        ASSERT_NE(preset, list.end()) << k.preset;
        c->send(p::SetTransferFunction{0, preset->domain, preset->points});
        EXPECT_EQ(screenshot(*c), byDefault) << k.dataset;
    }
}

TEST_F(PresetsGLTest, TheChestCtDemoLeadsTheCatalog) {
    auto c = greeted();
    c->send(p::ListDatasets{});
    auto m = c->waitMessage("datasets", TIMEOUT);
    ASSERT_TRUE(m);
    const auto& datasets = std::get<p::Datasets>(*m).datasets;
    ASSERT_FALSE(datasets.empty());
    const p::DatasetInfo& first = datasets.front();
    EXPECT_EQ(first.id, "demo:chest-ct");
    EXPECT_EQ(first.modality, "CT");
    EXPECT_EQ(first.voxelType, "int16");
    ASSERT_TRUE(first.valueRange);
    // Hounsfield units: air at -1000, cortical bone far above soft tissue.
    EXPECT_EQ((*first.valueRange)[0], -1000.0);
    EXPECT_GT((*first.valueRange)[1], 900.0);
}

}  // namespace
}  // namespace obscura
