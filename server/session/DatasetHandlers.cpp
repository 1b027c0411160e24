// The session's datasets and meshes: listing, opening (with a label
// volume) and adding meshes. Loading blocks, so it runs on the blocking pool
// and the result comes back to the strand.
#include <algorithm>

#include <boost/asio/post.hpp>

#include "obscura/render/MeshSource.h"
#include "obscura/session/Session.h"
#include "obscura/volume/LabelVolume.h"
#include "render/ao/TriangleMesh.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

// The label volume open_dataset names (`labels`; "" = none), loaded from the
// catalog and checked against the dataset (obscura/volume/LabelVolume.h).
struct SessionLabels {
    std::shared_ptr<const Volume> volume;  // null: none
    std::uint64_t volumeId = 0;
    std::optional<ErrorCode> code;  // set when the labels cannot be used
    std::string error;
};

SessionLabels loadSessionLabels(DatasetCatalog& catalog, const std::string& id,
                                const std::string& requester,
                                const Result<LoadedDataset>& dataset) {
    SessionLabels labels;
    if (id.empty() || !dataset) return labels;
    auto loaded = catalog.open(id, requester);
    if (!loaded) {
        labels.code = ErrorCode::NotFound;
        labels.error = "labels: " + loaded.message();
        return labels;
    }
    if (Status s = checkLabelVolume(*loaded->volume, *dataset->volume); !s) {
        labels.code = ErrorCode::BadValue;
        labels.error = s.message();
        return labels;
    }
    labels.volume = loaded->volume;
    labels.volumeId = loaded->volumeId;
    return labels;
}

// The error code and field for a mesh that does not load.
std::pair<ErrorCode, const char*> meshError(const std::string& why) {
    const bool tooLarge = why.find("over the limit") != std::string::npos;
    const bool missing = why.find("no mesh file") != std::string::npos ||
                         why.find("cannot open") != std::string::npos;
    const bool transformAtFault = why.find("transform") != std::string::npos;
    return {tooLarge  ? ErrorCode::TooLarge
            : missing ? ErrorCode::NotFound
                      : ErrorCode::BadValue,
            transformAtFault ? "transform" : "source"};
}

}  // namespace

void Session::on(std::uint32_t seq, const protocol::ListDatasets&) {
    // Describing a dataset never listed loads it once: off the strand.
    auto self = shared_from_this();
    runBlocking(seq, [self, seq] {
        auto datasets = self->mContext.catalog.list(self->mSessionId);
        net::post(self->mExecutor, [self, seq, datasets = std::move(datasets)]() mutable {
            self->sendMessage(protocol::Datasets{seq, std::move(datasets)});
        });
    });
}

void Session::on(std::uint32_t seq, const protocol::OpenDataset& m) {
    auto self = shared_from_this();
    runBlocking(seq, [self, seq, id = m.datasetId, labelsId = m.labels] {
        // A large file whose pyramid is not ready: a background job.
        if (auto job = self->mContext.catalog.openInBackground(
                id, self->mSessionId, self->mClientId, self->pyramidListener())) {
            net::post(self->mExecutor, [self, seq, id, labelsId, job = std::move(*job)] {
                self->waitForPyramid(seq, id, labelsId, job);
            });
            return;
        }
        auto loaded = self->mContext.catalog.open(id, self->mSessionId);
        auto labels = loadSessionLabels(self->mContext.catalog, labelsId, self->mSessionId, loaded);
        net::post(self->mExecutor, [self, seq, loaded = std::move(loaded),
                                    labels = std::move(labels)] {
            if (self->closing()) return;
            if (!loaded)
                return self->sendError(seq, ErrorCode::NotFound, loaded.message(), "dataset_id");
            if (labels.code) return self->sendError(seq, *labels.code, labels.error, "labels");
            self->leavePyramid();  // PyramidHandlers.cpp: this dataset instead
            self->showDataset(seq, *loaded, labels.volume, labels.volumeId);
        });
    });
}

// add_mesh: reading and parsing a file blocks, so on the pool; the scene
// changes on the strand. Errors name the field at fault.
void Session::on(std::uint32_t, const protocol::AddMesh& m) {
    glm::mat4 transform(1.0f);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            transform[c][r] = static_cast<float>(m.transform[static_cast<std::size_t>(r * 4 + c)]);
    auto self = shared_from_this();
    runBlocking(m.seq, [self, m, transform] {
        auto loaded = loadClientMesh(self->mContext.catalog.dataDir(), m.source, transform);
        net::post(self->mExecutor, [self, m, loaded = std::move(loaded)]() mutable {
            if (self->closing()) return;
            if (!loaded) {
                const auto [code, field] = meshError(loaded.message());
                return self->sendError(m.seq, code, loaded.message(), field);
            }
            loaded->name = m.name;
            loaded->colour = glm::vec3(m.color[0], m.color[1], m.color[2]);
            loaded->opacity = static_cast<float>(m.opacity);
            std::vector<MeshInstance> meshes = self->mState.meshes;
            std::erase_if(meshes, [&](const MeshInstance& x) { return x.name == m.name; });
            meshes.push_back(std::move(*loaded));
            if (Status st = validateSceneMeshes(meshes); !st)
                return self->sendError(m.seq, ErrorCode::TooLarge, st.message(), "source");
            const std::uint64_t triangles = meshes.back().mesh->triangleCount();
            self->mState.meshes = std::move(meshes);
            self->sendMessage(protocol::MeshAdded{m.seq, m.name, triangles});
            self->submitState(std::max(m.seq, self->mLastSeq));
        });
    });
}

}  // namespace obscura
