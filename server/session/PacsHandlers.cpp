// The PACS messages of a session (docs/pacs.md): search_studies and
// open_series. The PACS work and the loading run on the blocking pool; the
// session's state changes on its strand. Patient data is never logged: node
// names and hashed UIDs only.
#include <algorithm>
#include <atomic>
#include <functional>

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>

#include "obscura/pacs/PacsService.h"
#include "obscura/render/Scene.h"
#include "obscura/session/Session.h"
#include "obscura/util/CancelToken.h"
#include "obscura/util/TaskId.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;
using Kind = pacs::PacsError::Kind;

namespace {

ErrorCode errorCodeFor(Kind kind) {
    switch (kind) {
        case Kind::NotFound:
            return ErrorCode::NotFound;
        case Kind::TooLarge:
            return ErrorCode::TooLarge;
        default:
            return ErrorCode::Internal;
    }
}

std::string describe(const pacs::PacsError& e) {
    switch (e.kind) {
        case Kind::Unavailable:
            return "PACS unavailable: " + e.message;
        case Kind::BadResponse:
            return "PACS sent a malformed answer: " + e.message;
        default:
            return e.message;
    }
}

// Pool work for a PACS task: an exception there would end the process
// (std::terminate on the pool thread); instead the task is freed and
// `failed` reports it to the session.
template <typename Work, typename Failed>
void runPacsTask(pacs::PacsService& service, std::uint32_t taskId, Work&& work, Failed&& failed) {
    try {
        work();
    } catch (const std::exception& e) {
        service.endTask(taskId);
        spdlog::error("PACS task {}: {}", taskId, e.what());
        failed();
    }
}

// Tells the session (if still there) that its PACS request failed on the
// server; deliverMessage posts to its strand.
void reportPacsFailure(const std::weak_ptr<Session>& weak, std::uint32_t seq) {
    auto self = weak.lock();
    if (!self) return;
    protocol::ErrorMessage error;
    error.seq = seq;
    error.code = ErrorCode::Internal;
    error.message = "the PACS request failed on the server";
    self->deliverMessage(std::move(error));
}

// What a finished retrieval hands back to the strand.
struct SeriesOutcome {
    std::optional<LoadedDataset> dataset;
    std::optional<pacs::PacsError> pacsError;
    std::string loadError;  // the series arrived but does not load
    bool cancelled = false;
};

// The retrieval's progress, at each whole percent of the instances, as
// `progress` messages of the task; a session that went away cancels it.
pacs::RetrieveHooks retrievalHooks(const std::weak_ptr<Session>& weak,
                                   const std::shared_ptr<std::atomic<bool>>& cancel,
                                   std::uint32_t seq, std::uint32_t taskId) {
    pacs::RetrieveHooks hooks;
    hooks.cancel = cancel.get();
    auto lastPercent = std::make_shared<std::uint32_t>(0);
    hooks.progress = [weak, cancel, lastPercent, seq, taskId](std::uint32_t received,
                                                              std::uint32_t total) {
        auto self = weak.lock();
        if (!self) return cancel->store(true);
        const std::uint32_t percent = total ? received * 100u / total : 0u;
        if (percent == *lastPercent && received != total) return;
        *lastPercent = percent;
        protocol::Progress p;
        p.seq = seq;
        p.taskId = taskId;
        p.fraction = total ? static_cast<double>(received) / total : 0.0;
        p.message = "retrieving " + std::to_string(received) + "/" + std::to_string(total);
        self->deliverMessage(std::move(p));
    };
    return hooks;
}

// The pyramid build's steps as `progress` messages of the task ("pyramid:
// building the pyramid: X of Y MB"); 1 is left for dataset_opened. A
// session that went away cancels the task, and so the build.
std::function<void(double, const std::string&)> pyramidReporter(
    const std::weak_ptr<Session>& weak, const std::shared_ptr<std::atomic<bool>>& cancel,
    std::uint32_t seq, std::uint32_t taskId) {
    return [weak, cancel, seq, taskId](double fraction, const std::string& stage) {
        auto self = weak.lock();
        if (!self) return cancel->store(true);
        protocol::Progress p;
        p.seq = seq;
        p.taskId = taskId;
        p.fraction = std::clamp(fraction, 0.0, 0.999);
        p.message = "pyramid: " + stage;
        self->deliverMessage(std::move(p));
    };
}

// The series' pyramid build reports to the client as its retrieval does, in
// whole percents, and stops when the task is cancelled.
struct SeriesPyramidHooks {
    CancelToken token;
    DatasetCatalog::BuildHooks hooks;
    SeriesPyramidHooks(std::function<void(double, const std::string&)> report,
                       std::shared_ptr<std::atomic<bool>> cancel) {
        hooks.cancel = &token;
        hooks.progress = [this, report = std::move(report), cancel = std::move(cancel),
                          lastPercent = -1](double fraction, const std::string& stage) mutable {
            const int percent = static_cast<int>(fraction * 100.0);
            if (percent != lastPercent) {
                lastPercent = percent;
                report(fraction, stage);
            }
            if (cancel->load()) token.cancel();
        };
    }
    SeriesPyramidHooks(const SeriesPyramidHooks&) = delete;
    SeriesPyramidHooks& operator=(const SeriesPyramidHooks&) = delete;
};

// The retrieved series as a dataset: whole, or bricked above the catalog's
// bricking threshold (its pyramid built from the loaded voxels, which are
// then freed).
SeriesOutcome loadSeries(const DatasetCatalog& catalog, const std::filesystem::path& dir,
                         const protocol::OpenSeries& m, const DatasetCatalog::BuildHooks& hooks) {
    SeriesOutcome out;
    auto volume = loadVolume(dir);
    if (!volume) {
        out.loadError = volume.message();
        return out;
    }
    // The cache directory is named by a hash; name the dataset by its origin.
    volume->name = "pacs:" + m.pacs + " " +
                   (volume->modality.empty() ? "" : volume->modality + " ") + "series";
    const std::string id = "pacs:" + m.pacs + ":" + m.seriesUid;
    // Keyed by the series' directory, itself a hash of node and UIDs.
    if (auto bricked = catalog.openInMemoryBricked(id, *volume, dir.string(), &hooks)) {
        if (!*bricked)
            out.loadError = bricked->message();
        else
            out.dataset = std::move(**bricked);
        return out;
    }
    LoadedDataset loaded;
    loaded.volumeId = volumeFingerprint(*volume);
    loaded.info = describeVolume(id, *volume, 256);
    loaded.volume = std::make_shared<const Volume>(std::move(*volume));
    out.dataset = std::move(loaded);
    return out;
}

}  // namespace

bool Session::refuseWithoutPacs(std::uint32_t seq, const std::string& node) {
    if (!mContext.pacs || !mContext.pacs->enabled()) {
        sendError(seq, ErrorCode::Unsupported, "no PACS nodes are configured on this server");
        return true;
    }
    if (!mContext.pacs->config().find(node)) {
        sendError(seq, ErrorCode::NotFound, "no PACS node '" + node + "'", "pacs");
        return true;
    }
    return false;
}

void Session::on(std::uint32_t, const protocol::SearchStudies& m) {
    if (refuseWithoutPacs(m.seq, m.pacs)) return;
    pacs::PacsService& service = *mContext.pacs;
    const std::uint32_t taskId = nextTaskId();
    auto cancel = service.beginTask(mClientId, taskId);
    if (!cancel)
        return sendError(m.seq, ErrorCode::BadState, "a PACS request of this session is running");
    // The filters hold patient names and ids: not logged.
    spdlog::info("session {}: search_studies on pacs {}", mSessionId, m.pacs);
    const pacs::StudyQuery query{m.patientName, m.patientId, m.modality, m.studyDate};
    net::post(mContext.blockingPool, [weak = weak_from_this(), &service, m, query, taskId, cancel,
                                      executor = mExecutor] {
        runPacsTask(
            service, taskId,
            [&] {
                auto found = service.search(m.pacs, query, cancel.get());
                service.endTask(taskId);
                net::post(executor, [weak, seq = m.seq, found = std::move(found)]() mutable {
                    auto self = weak.lock();
                    if (!self || self->closing()) return;
                    if (!found)
                        return self->sendError(seq, errorCodeFor(found.error().kind),
                                               describe(found.error()), "pacs");
                    self->sendMessage(protocol::Studies{seq, std::move(*found)});
                });
            },
            [&] { reportPacsFailure(weak, m.seq); });
    });
}

void Session::on(std::uint32_t, const protocol::OpenSeries& m) {
    if (refuseWithoutPacs(m.seq, m.pacs)) return;
    pacs::PacsService& service = *mContext.pacs;
    const std::uint32_t taskId = nextTaskId();
    auto cancel = service.beginTask(mClientId, taskId);
    if (!cancel)
        return sendError(m.seq, ErrorCode::BadState, "a PACS request of this session is running");
    spdlog::info("session {}: open_series on pacs {}, series {} (task {})", mSessionId, m.pacs,
                 pacs::PacsService::logTag(m.seriesUid), taskId);
    protocol::Progress started;
    started.seq = m.seq;
    started.taskId = taskId;
    started.message = "retrieving";
    sendMessage(started);
    net::post(
        mContext.blockingPool, [weak = weak_from_this(), &service, &catalog = mContext.catalog, m,
                                taskId, cancel, executor = mExecutor] {
            const pacs::RetrieveHooks hooks = retrievalHooks(weak, cancel, m.seq, taskId);
            // A series over the bricking threshold then builds its pyramid.
            SeriesPyramidHooks pyramidHooks(pyramidReporter(weak, cancel, m.seq, taskId), cancel);
            runPacsTask(
                service, taskId,
                [&] {
                    SeriesOutcome outcome;
                    auto dir = service.fetchSeries(m.pacs, m.studyUid, m.seriesUid, hooks);
                    if (!dir)
                        outcome.pacsError = dir.error();
                    else if (!cancel->load())
                        outcome = loadSeries(catalog, *dir, m, pyramidHooks.hooks);
                    outcome.cancelled = cancel->load();
                    service.endTask(taskId);
                    net::post(executor, [weak, m, taskId, outcome = std::move(outcome)]() mutable {
                        auto self = weak.lock();
                        if (!self || self->closing()) return;
                        self->finishSeries(m, taskId, std::move(outcome.dataset), outcome.pacsError,
                                           outcome.loadError, outcome.cancelled);
                    });
                },
                [&] { reportPacsFailure(weak, m.seq); });
        });
}

void Session::finishSeries(const protocol::OpenSeries& m, std::uint32_t taskId,
                           std::optional<LoadedDataset> loaded,
                           const std::optional<pacs::PacsError>& pacsError,
                           const std::string& loadError, bool cancelled) {
    if (cancelled) {
        protocol::Progress p;
        p.seq = m.seq;
        p.taskId = taskId;
        p.message = "cancelled";
        return sendMessage(p);
    }
    if (pacsError)
        return sendError(m.seq, errorCodeFor(pacsError->kind), describe(*pacsError),
                         pacsError->kind == Kind::NotFound ? "series_uid" : "");
    if (!loaded)
        return sendError(m.seq, ErrorCode::BadValue,
                         "the retrieved series does not load: " + loadError, "series_uid");
    showDataset(m.seq, *loaded, nullptr, 0);
}

bool Session::cancelPacsTask(std::uint32_t taskId) {
    return mContext.pacs && mContext.pacs->cancelTask(mClientId, taskId);
}

}  // namespace obscura
