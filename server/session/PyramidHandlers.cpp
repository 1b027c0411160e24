// open_dataset of a large file whose pyramid is not ready (issue 17,
// docs/large-volumes.md): the catalog builds or verifies it as a background
// job; the session polls the job on its strand, sends its progress
// (PROTOCOL.md `progress`: the open_dataset's seq, the job's task id, the
// fraction and the bytes done), and opens the dataset once the job is done.
// cancel_task stops this session's wait; the job stops when nobody waits.
#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>

#include "obscura/session/Session.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

// How often a waiting session asks for the job's progress.
constexpr auto POLL_PERIOD = std::chrono::milliseconds(200);

}  // namespace

struct Session::PyramidWait {
    explicit PyramidWait(const net::any_io_executor& executor) : timer(executor) {}
    std::uint32_t seq = 0;
    std::uint32_t taskId = 0;
    std::string datasetId;
    std::string labelsId;
    net::steady_timer timer;
    double sentFraction = -1.0;
    std::string sentMessage;
};

void Session::waitForPyramid(std::uint32_t seq, const std::string& datasetId,
                             const std::string& labelsId, Result<std::uint32_t> taskId) {
    if (!taskId) {
        // The job queue is full (max jobs waiting): nothing started.
        return sendError(seq, ErrorCode::TooLarge, "pyramid: " + taskId.message(), "dataset_id");
    }
    if (mPyramidWait && mPyramidWait->taskId == *taskId) {
        // The same file again: the same job, now answering this input.
        mPyramidWait->seq = seq;
        mPyramidWait->labelsId = labelsId;
        return;
    }
    leavePyramid();  // only the newest open_dataset is waited for
    if (closing()) {
        mContext.catalog.pyramidJobs().release(*taskId, mClientId);
        return;
    }
    spdlog::info("session {}: dataset {} waits for its pyramid (task {})", mSessionId, datasetId,
                 *taskId);
    mPyramidWait = std::make_shared<PyramidWait>(mExecutor);
    mPyramidWait->seq = seq;
    mPyramidWait->taskId = *taskId;
    mPyramidWait->datasetId = datasetId;
    mPyramidWait->labelsId = labelsId;
    auto early = std::move(mEarlyPyramidSteps);
    mEarlyPyramidSteps.clear();
    for (const auto& [id, step] : early)
        if (id == *taskId) pyramidProgress(id, step.first, step.second);
    pollPyramid(*taskId);
}

void Session::pollPyramid(std::uint32_t taskId) {
    if (!mPyramidWait || mPyramidWait->taskId != taskId || closing()) return;
    PyramidWait& wait = *mPyramidWait;
    const auto status = mContext.catalog.pyramidJobs().status(taskId);
    using State = JobStatus::State;
    if (status && !status->finished()) {
        // Steps come from the job itself (pyramidProgress); this catches the
        // start and the end.
        pyramidProgress(taskId, status->fraction,
                        status->state == State::Queued ? std::string("queued") : status->message);
        wait.timer.expires_after(POLL_PERIOD);
        wait.timer.async_wait(
            [weak = weak_from_this(), taskId](const boost::system::error_code& ec) {
                if (ec) return;  // cancelled: the wait ended
                if (auto self = weak.lock()) self->pollPyramid(taskId);
            });
        return;
    }
    const std::uint32_t seq = wait.seq;
    const std::string datasetId = wait.datasetId;
    const std::string labelsId = wait.labelsId;
    mPyramidWait.reset();
    if (status && status->state == State::Done)
        return pyramidReady(seq, datasetId, labelsId, taskId);
    if (status && status->state == State::Failed)
        return sendError(seq, ErrorCode::NotFound, "pyramid: " + status->message, "dataset_id");
    // Cancelled without this session's cancel (the server stops), or
    // forgotten: either way no dataset comes.
    sendError(seq, ErrorCode::BadState, "pyramid: the build was stopped", "dataset_id");
}

DatasetCatalog::PyramidProgress Session::pyramidListener() {
    return [weak = weak_from_this(), executor = mExecutor](std::uint32_t taskId, double fraction,
                                                           const std::string& stage) {
        net::post(executor, [weak, taskId, fraction, stage] {
            if (auto self = weak.lock()) self->pyramidProgress(taskId, fraction, stage);
        });
    };
}

void Session::pyramidProgress(std::uint32_t taskId, double fraction, const std::string& stage) {
    if (closing()) return;
    if (fraction == DatasetCatalog::PYRAMID_JOB_FINISHED) {
        // At once, not at the next poll (up to POLL_PERIOD later); before
        // waitForPyramid, its own first poll finds the job finished.
        if (mPyramidWait && mPyramidWait->taskId == taskId) pollPyramid(taskId);
        return;
    }
    if (!mPyramidWait || mPyramidWait->taskId != taskId) {
        // Perhaps the job this session is about to wait for: kept until
        // waitForPyramid (bounded: a build reports a few steps per slab).
        if (mEarlyPyramidSteps.size() < 256)
            mEarlyPyramidSteps.emplace_back(taskId, std::make_pair(fraction, stage));
        return;
    }
    PyramidWait& wait = *mPyramidWait;
    protocol::Progress progress;
    progress.seq = wait.seq;
    progress.taskId = wait.taskId;
    // 1 means done: sent once the dataset is open. Never backwards: a poll
    // may read an older step than the job has reported.
    progress.fraction = std::clamp(fraction, 0.0, 0.999);
    progress.message = "pyramid: " + stage;
    if (progress.fraction < wait.sentFraction ||
        (progress.fraction == wait.sentFraction && progress.message == wait.sentMessage))
        return;
    wait.sentFraction = progress.fraction;
    wait.sentMessage = progress.message;
    sendMessage(progress);
    mContext.renderService.progressToViewers(mClientId, progress);
}

void Session::pyramidReady(std::uint32_t seq, const std::string& datasetId,
                           const std::string& labelsId, std::uint32_t taskId) {
    // The job kept the dataset in the catalog: open() returns it at once
    // (it reads a file only if the catalog let it go): on the pool.
    auto self = shared_from_this();
    runBlocking(seq, [self, seq, datasetId, labelsId, taskId] {
        auto loaded = self->mContext.catalog.open(datasetId, self->mSessionId);
        net::post(self->mExecutor, [self, seq, taskId, labelsId, loaded = std::move(loaded)] {
            if (self->closing()) return;
            if (!loaded)
                return self->sendError(seq, ErrorCode::NotFound, loaded.message(), "dataset_id");
            protocol::Progress done;
            done.seq = seq;
            done.taskId = taskId;
            done.fraction = 1.0;
            done.message = loaded->warning.empty() ? "pyramid: ready"
                                                   : "pyramid: rebuilt (" + loaded->warning + ")";
            self->sendMessage(done);
            self->mContext.renderService.progressToViewers(self->mClientId, done);
            if (!labelsId.empty()) {
                // Labels of a bricked dataset would have to match its
                // level 0, which no label volume of one texture can.
                return self->sendError(seq, ErrorCode::BadValue,
                                       "labels are not supported on a bricked dataset", "labels");
            }
            self->showDataset(seq, *loaded, nullptr, 0);
        });
    });
}

bool Session::cancelPyramidTask(std::uint32_t taskId) {
    if (!mPyramidWait || mPyramidWait->taskId != taskId) return false;
    const std::uint32_t seq = mPyramidWait->seq;
    leavePyramid();
    protocol::Progress last;
    last.seq = seq;
    last.taskId = taskId;
    last.fraction = 1.0;
    last.message = "cancelled";
    sendMessage(last);
    mContext.renderService.progressToViewers(mClientId, last);
    spdlog::info("session {}: cancelled its wait for pyramid task {}", mSessionId, taskId);
    return true;
}

void Session::leavePyramid() {
    if (!mPyramidWait) return;
    mContext.catalog.stopWatchingPyramid(mClientId, mPyramidWait->taskId);
    mPyramidWait->timer.cancel();
    mContext.catalog.pyramidJobs().release(mPyramidWait->taskId, mClientId);
    mPyramidWait.reset();
}

}  // namespace obscura
