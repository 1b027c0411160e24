#include "obscura/session/RenderService.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "obscura/encode/FrameEncoder.h"
#include "obscura/encode/VideoStream.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/render/InterleavedResolve.h"
#include "obscura/render/Renderer.h"
#include "obscura/session/LinkAdaptation.h"
#include "obscura/session/LinkEstimator.h"
#include "obscura/session/MethodBands.h"
#include "obscura/session/ProtocolMapping.h"
#include "obscura/session/SlicePlanner.h"
#include "obscura/session/StillAccumulation.h"

namespace obscura {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

// An encoded frame kept for the session's viewers: they get copies with
// their own frame ids.
struct RenderService::EncodedFrame {
    std::uint64_t serial = 0;  // per session, increasing
    protocol::FrameHeader header;
    std::vector<std::uint8_t> payload;
    std::optional<protocol::Progress> progress;
    // An h264 frame's JPEG copy, for viewers that do not decode h264.
    std::optional<protocol::FrameHeader> jpegHeader;
    std::vector<std::uint8_t> jpegPayload;
};

struct RenderService::Client {
    struct Viewer {
        std::uint64_t clientId = 0;
        std::weak_ptr<FrameSink> sink;
        std::uint64_t sentSerial = 0;  // the last EncodedFrame it was sent
        std::string shareToken;        // the token it joined with
        bool awaitsKeyframe = true;    // h264: skips delta frames until an IDR
        bool decodesVideo = false;     // h264 in its hello.encodings; else JPEG copies
    };

    std::uint64_t id = 0;  // the requester of its background work (BackgroundTaskSource)
    std::weak_ptr<FrameSink> sink;
    // The state of the scheduler's newest version for this client, and when
    // it arrived.
    std::optional<ViewState> state;
    Clock::time_point stateAt{};
    // How many states the session has sent: the jitter seed of interactive
    // frames, the same for the same inputs however the frames fell.
    std::uint32_t stateNumber = 0;
    SessionTimings timings;
    // The last render failure this client was told about (render thread
    // only), so a scene that cannot be drawn gives one error, not one per
    // input, until it renders again.
    std::string lastRenderError;
    // Shared sessions: who watches this one, or whom this one watches.
    std::vector<Viewer> viewers;
    std::uint64_t watching = 0;
    std::shared_ptr<const EncodedFrame> lastFrame;
    std::uint64_t nextSerial = 1;
    // The background task its frames wait for (0: none) and its source, the
    // input that started the wait, when its progress was last sent, the last
    // task whose failure this client was told about, the task it cancelled
    // last, and whether it was told that the job queue refused its request.
    std::uint32_t waitTask = 0;
    BackgroundTaskSource* waitSource = nullptr;
    std::uint32_t waitSeq = 0;
    Clock::time_point waitReported{};
    std::uint32_t failureReported = 0;
    std::uint32_t cancelledTask = 0;
    bool refusalReported = false;
    // Render thread only: progressive frames sent since the accumulation
    // began (their `pass`), and the still refined over several frames.
    std::uint16_t progressiveSent = 0;
    // When the last progress of a structure's build without a frame went.
    Clock::time_point buildProgressSent{};
    StillAccumulation still;
    // Render thread only: the frame being drawn in slices, and the cost
    // model that sizes them.
    std::unique_ptr<SlicedFrame> sliced;
    SliceCost sliceCost;
    // The progressive pass at which the idle still's refinement began: 0,
    // or the first after a bricked volume's paging converged; nothing
    // before it began (render thread only).
    std::optional<int> stillBegins;
    // Whether its method's last frame multiplied its passes by the scene's
    // passFactor (stat stillRefinable), so that a screenshot drawn at the
    // refined still's passes is sized as the dearer frame it is.
    bool passesMultiplied = false;
    // Render thread only: the cost of a step of a method that bands its own
    // batches (MethodBands.h), which sizes those bands.
    SliceCost bandCost;
    SliceCost sweepCost;  // ns per pixel and sweep step (dos, mdos)
    // Its h264 stream (encode workers only, one job at a time; VideoStream.h).
    VideoStream video;
    // Its link as acks show it, and the quality chosen for it.
    LinkEstimator link;
    LinkAdaptation adaptation;
};

// What the loop asks renderOne for, decided under the lock.
struct RenderService::Request {
    WorkKind kind = WorkKind::Interactive;  // the encoder pool's priority
    Clock::time_point stateAt{};            // when the drawn state arrived
    double admissionScale = 1.0;            // the scheduler's factor on the interactive scale
    LinkChoice link;                        // the link adaptation's, when the frame began
    bool screenshot = false;
    std::uint32_t seq = 0;
    std::uint32_t stateNumber = 0;  // the client's, when the state was taken
    std::uint16_t pass = 0;
    bool interactive() const { return kind == WorkKind::Interactive; }
    // request_still or screenshot: one frame, no refinement.
    bool still() const { return kind == WorkKind::Still; }
};

// A frame drawn in slices (bands of rows), between its first slice and its
// last: what it draws, and the rows drawn so far.
struct RenderService::SlicedFrame {
    WorkKind kind = WorkKind::Interactive;
    std::uint64_t version = 0;
    Request request;
    ViewState state;
    std::uint32_t frameIndex = 0;  // the jitter seed: the same for every band
    Frame frame;                   // the whole viewport; rows [0, rowsDone) drawn
    int rowsDone = 0;
    int stepsDone = 0;             // a sweep in ranges (drawSweep): its steps drawn so far,
    int sweepBands = 1;            // and bands of rows per slice
    Clock::duration renderTime{};  // of the slices so far
};

struct RenderService::Outcome {
    bool partial = false;             // a slice drawn, rows left to draw
    double pixelSamples = 0.0;        // drawn by this turn (the session's cap)
    Clock::duration earlierSlices{};  // a frame drawn in slices: the time of all but the last
    bool rendered = false;
    bool progressive = false;  // the method reported a sample count
    bool converged = false;
    std::optional<PendingTask> pendingTask;  // the frame's background wait
    std::chrono::nanoseconds inputCost{};    // WorkResult::inputCost
};

struct RenderService::Job {
    std::shared_ptr<Client> client;
    std::uint32_t frameId = 0;
    protocol::FrameHeader header;
    Frame frame;
    int jpegQuality = 85;
    double videoBitrateFactor = 1.0;
    std::optional<protocol::Progress> progress;
    bool interactive = false;
    Clock::time_point stateAt{};  // interactive: latency runs from here
};

class RenderService::RendererHolder {
  public:
    EglContext context;
    std::unique_ptr<Renderer> renderer;
};

RenderService::RenderService(RenderServiceOptions options, ServerMetrics& metrics)
    : mOptions(std::move(options)),
      mMetrics(metrics),
      mScheduler({std::chrono::milliseconds(mOptions.idleMs), mOptions.maxFramesInFlight,
                  std::chrono::milliseconds(mOptions.interactiveBudgetMs), 0.25,
                  mOptions.maxPixelSamplesPerSecond}) {
    BackgroundServiceOptions background = mOptions.background;
    background.background = true;
    // Leave a core to the render thread (llvmpipe renders on the CPU).
    background.threadsPerJob =
        static_cast<int>(std::max(2u, std::thread::hardware_concurrency()) - 1);
    background.jobs.onCountsChanged = [&metrics = mMetrics](std::size_t queued,
                                                            std::size_t running) {
        // Running first: /metrics reads queued, then running, so a job that
        // moves from the queue to a worker is always counted in one of them.
        metrics.backgroundJobsRunning = running;
        metrics.backgroundJobsQueued = queued;
    };
    mServices = BackgroundServices::create(background);
}

RenderService::~RenderService() {
    stop();
}

Status RenderService::start() {
    std::promise<Status> started;
    auto future = started.get_future();
    mEncoders = std::make_unique<EncoderPool>(
        mOptions.encodeWorkers > 0 ? mOptions.encodeWorkers : EncoderPool::defaultWorkers());
    mRenderThread = std::thread([this, &started] { renderLoop(&started); });
    Status status = future.get();
    if (!status) stop();
    return status;
}

void RenderService::stop() {
    {
        std::lock_guard lock(mMutex);
        mStopping = true;
    }
    mWake.notify_all();
    if (mRenderThread.joinable()) mRenderThread.join();
    if (mEncoders) mEncoders->stop();
}

std::uint64_t RenderService::addClient(std::weak_ptr<FrameSink> sink) {
    std::lock_guard lock(mMutex);
    const std::uint64_t id = mNextClient++;
    auto client = std::make_shared<Client>();
    client->id = id;
    client->sink = std::move(sink);
    client->video.configure(mOptions.video);
    client->adaptation = LinkAdaptation(mOptions.targetLatencyMs);
    mClients.emplace(id, std::move(client));
    mScheduler.addSession(id);
    return id;
}

void RenderService::removeClient(std::uint64_t client) {
    SinkRefs keep;  // released after the lock (see SinkRefs)
    std::lock_guard lock(mMutex);
    auto it = mClients.find(client);
    if (it == mClients.end()) return;
    // The owner left: its viewers' sessions end too.
    for (const auto& viewer : it->second->viewers) {
        auto v = mClients.find(viewer.clientId);
        if (v != mClients.end()) v->second->watching = 0;
        if (auto sink = viewer.sink.lock()) {
            sink->watchedSessionEnded("owner_left");
            keep.push_back(std::move(sink));
        }
    }
    if (const std::uint64_t owner = it->second->watching) {
        if (auto o = mClients.find(owner); o != mClients.end()) {
            std::erase_if(o->second->viewers,
                          [&](const Client::Viewer& v) { return v.clientId == client; });
            tellOwnerViewers(*o->second, protocol::ViewerChange::Left, keep);
        }
    }
    // Its background work stops unless another session waits for it too.
    mServices->releaseAll(client);
    mDeparted.push_back(client);  // its kept sweep goes on the render thread
    mClients.erase(it);
    mScheduler.removeSession(client);
}

void RenderService::tellOwnerViewers(Client& owner, protocol::ViewerChange change, SinkRefs& keep) {
    auto sink = owner.sink.lock();
    if (!sink) return;
    sink->deliverMessage(
        protocol::ViewerEvent{change, static_cast<std::uint32_t>(owner.viewers.size())});
    keep.push_back(std::move(sink));
}

std::uint32_t RenderService::revokeShare(std::uint64_t ownerId, const std::string& shareToken) {
    SinkRefs keep;
    std::lock_guard lock(mMutex);
    auto owner = mClients.find(ownerId);
    if (owner == mClients.end()) return 0;
    std::uint32_t closed = 0;
    auto& viewers = owner->second->viewers;
    for (auto it = viewers.begin(); it != viewers.end();) {
        if (it->shareToken != shareToken) {
            ++it;
            continue;
        }
        if (auto v = mClients.find(it->clientId); v != mClients.end()) v->second->watching = 0;
        if (auto sink = it->sink.lock()) {
            sink->watchedSessionEnded("share_revoked");
            keep.push_back(std::move(sink));
        }
        it = viewers.erase(it);
        ++closed;
    }
    if (closed != 0) tellOwnerViewers(*owner->second, protocol::ViewerChange::Left, keep);
    return closed;
}

protocol::Expected<std::uint32_t, protocol::ErrorCode> RenderService::addViewer(
    const std::string& sessionId, std::uint64_t viewer, std::uint32_t maxViewers,
    const std::string& shareToken, bool decodesVideo) {
    SinkRefs keep;
    std::lock_guard lock(mMutex);
    auto self = mClients.find(viewer);
    if (self == mClients.end()) return protocol::ErrorCode::Internal;
    std::shared_ptr<Client> owner;
    std::uint64_t ownerId = 0;
    for (const auto& [id, c] : mClients) {
        if (id == viewer) continue;
        auto sink = c->sink.lock();
        if (sink && sink->sessionId() == sessionId) {
            owner = c;
            ownerId = id;
        }
        if (sink) keep.push_back(std::move(sink));
    }
    if (!owner || owner->watching != 0) return protocol::ErrorCode::NotFound;
    if (owner->viewers.size() >= maxViewers) return protocol::ErrorCode::TooLarge;
    owner->viewers.push_back({viewer, self->second->sink, 0, shareToken, true, decodesVideo});
    if (decodesVideo) owner->video.requestKeyframe();  // the viewer's stream starts there
    self->second->watching = ownerId;
    tellOwnerViewers(*owner, protocol::ViewerChange::Joined, keep);
    feedViewers(*owner, keep);
    return static_cast<std::uint32_t>(owner->viewers.size());
}

void RenderService::feedViewers(Client& client, SinkRefs& keep) {
    if (!client.lastFrame) return;
    const EncodedFrame& frame = *client.lastFrame;
    for (auto& viewer : client.viewers) {
        if (viewer.sentSerial >= frame.serial) continue;
        auto sink = viewer.sink.lock();
        if (!sink) continue;
        const bool jpegCopy =
            frame.header.encoding == protocol::Encoding::H264 && !viewer.decodesVideo;
        if (jpegCopy && !frame.jpegHeader) continue;  // encoded before it joined
        if (frame.header.encoding == protocol::Encoding::H264 && !jpegCopy) {
            // A skipped access unit breaks the chain until the next keyframe.
            const bool key = frame.header.flags & protocol::FRAME_KEYFRAME;
            if (viewer.sentSerial + 1 != frame.serial && !key) viewer.awaitsKeyframe = true;
            if (viewer.awaitsKeyframe && !key) {
                client.video.requestKeyframe();
                continue;
            }
            viewer.awaitsKeyframe = false;
        }
        keep.push_back(sink);
        // A viewer behind gets only the newest frame once its window opens.
        const std::optional<std::uint32_t> frameId = mScheduler.reserveFrame(viewer.clientId);
        if (!frameId) continue;
        protocol::FrameHeader header = jpegCopy ? *frame.jpegHeader : frame.header;
        header.frameId = *frameId;
        auto bytes = std::make_shared<const std::vector<std::uint8_t>>(
            protocol::encodeFrame(header, jpegCopy ? frame.jpegPayload : frame.payload));
        viewer.sentSerial = frame.serial;
        if (frame.progress) {
            protocol::Progress progress = *frame.progress;
            progress.frameId = header.frameId;
            sink->deliverProgressiveFrame(header.frameId, std::move(bytes), std::move(progress));
        } else {
            sink->deliverFrame(header.frameId, std::move(bytes));
        }
    }
}

void RenderService::update(std::uint64_t client, ViewState state, std::uint32_t seq) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end()) return;
        const auto now = Clock::now();
        it->second->state = std::move(state);
        it->second->stateAt = now;
        ++it->second->stateNumber;
        mScheduler.update(client, seq, now);
        ++mWakeCount;
    }
    mWake.notify_all();
}

bool RenderService::requestStill(std::uint64_t client, std::uint32_t seq, bool screenshot) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end() || !mScheduler.requestStill(client, seq, screenshot)) return false;
        ++mWakeCount;
    }
    mWake.notify_all();
    return true;
}

bool RenderService::cancelTask(std::uint64_t client, std::uint32_t taskId) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end() || taskId == 0 || it->second->waitTask != taskId) return false;
        BackgroundTaskSource* source = it->second->waitSource;
        // This session stops waiting; the job stops unless others wait.
        if (source == nullptr || !source->cancel(taskId, client)) return false;
        it->second->cancelledTask = taskId;  // the loop reports it at once
        ++mWakeCount;
    }
    mWake.notify_all();
    spdlog::info("background task {}: a client cancelled its wait", taskId);
    return true;
}

void RenderService::noteTaskWait(Client& c, const std::optional<PendingTask>& pending,
                                 std::uint32_t seq, SinkRefs& keep) {
    if (!pending || pending->source == nullptr) {
        // Ready, or another method now: it waits for no job any more.
        c.waitTask = 0;
        c.waitSource = nullptr;
        c.refusalReported = false;
        mServices->releaseAll(c.id);
        return;
    }
    if (pending->refused) {
        // The job queue is full: nothing started; a later frame asks again.
        c.waitTask = 0;
        if (c.refusalReported) return;
        c.refusalReported = true;
        auto sink = c.sink.lock();
        if (!sink) return;
        protocol::ErrorMessage error;
        error.seq = seq;
        error.code = protocol::ErrorCode::TooLarge;
        error.message = pending->message + "; frames use the method's plain shading";
        sink->deliverMessage(error);
        keep.push_back(std::move(sink));
        return;
    }
    c.refusalReported = false;
    if (!pending->failed) {
        if (c.waitTask != pending->taskId || c.waitSource != pending->source) {
            c.waitTask = pending->taskId;
            c.waitSource = pending->source;
            c.waitSeq = seq;
            c.waitReported = {};  // report at once
            c.cancelledTask = 0;  // waits again, maybe for a job it left before
            ++mWakeCount;
        }
        return;
    }
    // Cancelled or failed before this client heard of it: tell it once.
    c.waitTask = 0;
    c.waitSource = pending->source;  // what tellViewersTaskEnded asks
    if (c.failureReported == pending->taskId) return;
    c.failureReported = pending->taskId;
    tellViewersTaskEnded(c, pending->taskId, keep);
    auto sink = c.sink.lock();
    if (!sink) return;
    protocol::ErrorMessage error;
    error.seq = seq;
    error.code = protocol::ErrorCode::BadState;
    error.message = pending->message + "; frames use the method's plain shading";
    sink->deliverMessage(error);
    keep.push_back(std::move(sink));
}

void RenderService::progressToViewers(std::uint64_t owner, const protocol::Progress& progress) {
    SinkRefs keep;  // released after the lock (a sink's last reference ends its session)
    std::lock_guard lock(mMutex);
    if (auto it = mClients.find(owner); it != mClients.end())
        deliverToViewers(*it->second, progress, keep);
}

void RenderService::deliverToViewers(Client& c, const protocol::Progress& progress,
                                     SinkRefs& keep) {
    // Not an answer to anything the viewer sent: no seq (the owner's input
    // numbers mean nothing to it). Control messages are outside the
    // flow-control window, so a viewer that acks slowly still gets them.
    protocol::Progress copy = progress;
    copy.seq.reset();
    for (const auto& viewer : c.viewers) {
        auto sink = viewer.sink.lock();
        if (!sink) continue;
        sink->deliverMessage(copy);
        keep.push_back(std::move(sink));
    }
}

void RenderService::tellViewersTaskEnded(Client& c, std::uint32_t taskId, SinkRefs& keep) {
    if (c.viewers.empty()) return;
    // The owner gets an error that invites it to change a method parameter;
    // a viewer cannot, so it learns of the end as progress instead:
    // fraction 1 (no more progress comes) and what happened.
    // The job may run on for other sessions after this one cancelled.
    if (c.waitSource == nullptr) return;
    const std::string kind(c.waitSource->taskKind());
    const auto status = c.waitSource->taskStatus(taskId);
    const bool cancelled =
        taskId == c.cancelledTask || (status && status->state == BackgroundTaskState::Cancelled);
    protocol::Progress progress;
    progress.taskId = taskId;
    progress.fraction = 1.0;
    progress.message = cancelled ? kind + ": cancelled"
                       : status  ? status->message
                                 : kind + " ended";  // an old task, forgotten
    progress.message += "; frames use the method's plain shading";
    deliverToViewers(c, progress, keep);
}

void RenderService::pollBackgroundTask(Client& c, FrameSink& sink, Clock::time_point now,
                                       std::optional<Clock::time_point>& nextDeadline,
                                       SinkRefs& keep) {
    constexpr auto PERIOD = std::chrono::milliseconds(250);
    if (c.waitTask == c.cancelledTask) {
        // cancel_task: this session's wait ended, whatever the job does.
        protocol::ErrorMessage error;
        error.seq = c.waitSeq;
        error.code = protocol::ErrorCode::BadState;
        error.message =
            c.waitSource->cancelledMessage(c.waitTask) + "; frames use the method's plain shading";
        sink.deliverMessage(error);
        tellViewersTaskEnded(c, c.waitTask, keep);
        c.failureReported = c.waitTask;
        c.waitTask = 0;
        return;
    }
    const std::string kind(c.waitSource->taskKind());
    auto status = c.waitSource->taskStatus(c.waitTask);
    const bool running = status && status->state == BackgroundTaskState::Running;
    if (running && now < c.waitReported + PERIOD) {
        const auto due = c.waitReported + PERIOD;
        if (!nextDeadline || due < *nextDeadline) nextDeadline = due;
        return;
    }
    c.waitReported = now;
    if (!status) {
        c.waitTask = 0;
        return;
    }
    protocol::Progress progress;
    progress.seq = c.waitSeq;
    progress.taskId = c.waitTask;
    switch (status->state) {
        case BackgroundTaskState::Running:
            progress.fraction = std::clamp(status->fraction, 0.0, 0.999);
            progress.message = kind + ": " + status->message;
            sink.deliverMessage(progress);
            deliverToViewers(c, progress, keep);
            if (!nextDeadline || now + PERIOD < *nextDeadline) nextDeadline = now + PERIOD;
            return;
        case BackgroundTaskState::Done:
            progress.fraction = 1.0;
            progress.message = kind + ": done";
            sink.deliverMessage(progress);
            deliverToViewers(c, progress, keep);
            // Draw the state again, now with the preprocessing.
            mScheduler.redrawFinal(c.id);
            break;
        case BackgroundTaskState::Failed:
        case BackgroundTaskState::Cancelled: {
            protocol::ErrorMessage error;
            error.seq = c.waitSeq;
            error.code = status->state == BackgroundTaskState::Cancelled
                             ? protocol::ErrorCode::BadState
                             : protocol::ErrorCode::Internal;
            error.message = status->message + "; frames use the method's plain shading";
            sink.deliverMessage(error);
            tellViewersTaskEnded(c, c.waitTask, keep);
            c.failureReported = c.waitTask;
            break;
        }
    }
    c.waitTask = 0;
}

std::optional<protocol::SessionStats> RenderService::sessionStats(std::uint64_t client) const {
    std::lock_guard lock(mMutex);
    auto it = mClients.find(client);
    if (it == mClients.end()) return std::nullopt;
    protocol::SessionStats stats = it->second->timings.summary(mScheduler.framesBlocked(client),
                                                               mScheduler.usedSeconds(client));
    stats.link = linkStats(*it->second);
    return stats;
}

protocol::LinkStats RenderService::linkStats(const Client& c) {
    const LinkEstimator::Estimates e = c.link.estimates();
    const LinkChoice& choice = c.adaptation.choice();
    protocol::LinkStats s;
    s.rttMs = e.rttSmoothedMs;
    s.rttMinMs = e.rttMinMs;
    s.deliveryKbps = e.deliveryBitsPerSecond / 1000.0;
    s.latencyEstimateMs = c.adaptation.latencyEstimateMs();
    s.targetLatencyMs = c.adaptation.targetMs();
    s.level = static_cast<std::uint32_t>(choice.level);
    s.scaleFactor = choice.scaleFactor;
    const auto clientQuality =
        c.state ? static_cast<int>(c.state->quality.jpegQuality) : choice.jpegQualityCap;
    s.jpegQuality = static_cast<std::uint32_t>(std::min(clientQuality, choice.jpegQualityCap));
    s.videoKbps = c.video.bitrateKbps();
    s.changes = c.adaptation.changes();
    s.clientHeldMs = e.clientHeldMs;
    return s;
}

std::string RenderService::sessionMetricsText() const {
    // One family at a time (the exposition format wants each family's
    // samples together), one sample per session.
    struct Family {
        const char* name;
        const char* type;
        const char* help;
        std::string samples;
    };
    std::array<Family, 12> families{{
        {"obscura_session_latency_us",
         "gauge",
         "Input to frame handed over (recent interactive frames)",
         {}},
        {"obscura_session_queue_wait_us",
         "gauge",
         "Input to render start (recent interactive frames)",
         {}},
        {"obscura_session_render_us", "gauge", "Render time of recent frames", {}},
        {"obscura_session_encode_us", "gauge", "Encode time of recent frames", {}},
        {"obscura_session_frames_dropped",
         "counter",
         "States never drawn: the window was full",
         {}},
        {"obscura_session_render_seconds",
         "counter",
         "Render time charged by the fair scheduler",
         {}},
        {"obscura_session_rtt_ms", "gauge", "Frame-to-ack delay, smoothed", {}},
        {"obscura_session_rtt_min_ms", "gauge", "Frame-to-ack delay, least of 10 s", {}},
        {"obscura_session_delivery_kbps", "gauge", "Delivery rate from frame acks", {}},
        {"obscura_session_link_level",
         "gauge",
         "Link adaptation level (0: the client's own quality)",
         {}},
        {"obscura_session_latency_estimate_ms",
         "gauge",
         "Input to frame shown, as the link adaptation estimates it",
         {}},
        {"obscura_session_client_held_ms",
         "gauge",
         "Time the client held frames before acking (frame_ack held_ms), smoothed",
         {}},
    }};
    {
        std::lock_guard lock(mMutex);
        for (const auto& [id, client] : mClients) {
            const protocol::SessionStats s =
                client->timings.summary(mScheduler.framesBlocked(id), mScheduler.usedSeconds(id));
            const std::string label = "{client=\"" + std::to_string(id) + "\"";
            const auto quantiles = [&](Family& f, std::uint32_t p50, std::uint32_t p95) {
                f.samples += std::string(f.name) + label + ",quantile=\"0.5\"} " +
                             std::to_string(p50) + "\n" + f.name + label + ",quantile=\"0.95\"} " +
                             std::to_string(p95) + "\n";
            };
            quantiles(families[0], s.latencyP50Us, s.latencyP95Us);
            quantiles(families[1], s.queueWaitP50Us, s.queueWaitP95Us);
            quantiles(families[2], s.renderP50Us, s.renderP95Us);
            quantiles(families[3], s.encodeP50Us, s.encodeP95Us);
            const auto value = [&](Family& f, const auto v) {
                f.samples += std::string(f.name) + label + "} " + std::to_string(v) + "\n";
            };
            value(families[4], s.framesDropped);
            value(families[5], s.renderSeconds);
            const protocol::LinkStats link = linkStats(*client);
            value(families[6], link.rttMs);
            value(families[7], link.rttMinMs);
            value(families[8], link.deliveryKbps);
            value(families[9], link.level);
            value(families[10], link.latencyEstimateMs);
            value(families[11], link.clientHeldMs);
        }
    }
    std::string out;
    for (const Family& f : families)
        out += std::string("# HELP ") + f.name + " " + f.help + ".\n# TYPE " + f.name + " " +
               f.type + "\n" + f.samples;
    return out;
}

namespace {

// A frame ack, for the link estimate and the adaptation it drives.
void noteAck(std::uint64_t client, LinkEstimator& link, LinkAdaptation& adaptation,
             std::uint32_t frameId, std::chrono::microseconds held) {
    const auto now = std::chrono::steady_clock::now();
    const auto sample = link.onAck(frameId, now, held);
    if (!sample) return;
    const auto e = link.estimates();
    if (adaptation.update(*sample, e, now))
        spdlog::info("session {}: link level {} (latency {:.0f} ms, rtt {:.1f} ms, {:.0f} kbit/s)",
                     client, adaptation.choice().level, adaptation.latencyEstimateMs(), e.rttMinMs,
                     e.deliveryBitsPerSecond / 1000.0);
    spdlog::debug("link {}: frame {} {} B, ack after {} us, rate {:.0f} kbit/s", client, frameId,
                  sample->bytes,
                  std::chrono::duration_cast<std::chrono::microseconds>(sample->ackDelay).count(),
                  e.deliveryBitsPerSecond / 1000.0);
}

}  // namespace

void RenderService::acknowledge(std::uint64_t client, std::uint32_t frameId,
                                std::chrono::microseconds held) {
    {
        std::lock_guard lock(mMutex);
        mScheduler.acknowledge(client, frameId);
        if (auto it = mClients.find(client); it != mClients.end())
            noteAck(client, it->second->link, it->second->adaptation, frameId, held);
        ++mWakeCount;
    }
    mWake.notify_all();
}

void RenderService::noteRoundTrip(std::uint64_t client, std::chrono::microseconds rtt) {
    std::lock_guard lock(mMutex);
    if (auto it = mClients.find(client); it != mClients.end())
        it->second->link.onRoundTrip(rtt, Clock::now());
}

void RenderService::release(std::uint64_t client, std::uint32_t frameId) {
    {
        std::lock_guard lock(mMutex);
        mScheduler.release(client, frameId);
        markStreamBroken(client);
        ++mWakeCount;
    }
    mWake.notify_all();
}

void RenderService::requestKeyframe(std::uint64_t client) {
    std::lock_guard lock(mMutex);
    markStreamBroken(client);
}

void RenderService::markStreamBroken(std::uint64_t client) {
    auto it = mClients.find(client);
    if (it == mClients.end()) return;
    // A viewer's frames are copies of its owner's stream: the owner's
    // encoder restarts it, and the viewer waits for that keyframe.
    auto owner = mClients.find(it->second->watching);
    if (owner == mClients.end()) return it->second->video.requestKeyframe();
    for (auto& viewer : owner->second->viewers)
        if (viewer.clientId == client) viewer.awaitsKeyframe = true;
    owner->second->video.requestKeyframe();
}

void RenderService::renderLoop(std::promise<Status>* started) {
    mRenderer = std::make_unique<RendererHolder>();
    {
        auto context = EglContext::create(mOptions.egl);
        if (!context) {
            started->set_value(context.error());
            return;
        }
        mRenderer->context = std::move(*context);
        if (Status st = mRenderer->context.makeCurrent(); !st) {
            started->set_value(st);
            return;
        }
        mRenderer->renderer =
            std::make_unique<Renderer>(mOptions.cacheBudgetBytes, mOptions.renderLimits);
        mRenderer->renderer->setBackgroundServices(mServices);
        const int sliceMs = mOptions.sliceBudgetMs != 0
                                ? std::max(mOptions.sliceBudgetMs, 0)
                                : (mRenderer->renderer->softwareRasteriser() ? 30 : 8);
        mSliceBudget = std::chrono::milliseconds(sliceMs);
        {
            std::lock_guard lock(mMutex);
            mScheduler.setSliceBudget(mSliceBudget);
        }
        mMetrics.structureCache.publish(mRenderer->renderer->cache().stats());  // the budget
        mGpuDescription = mRenderer->context.describe();
        for (const auto& method : mRenderer->renderer->methods())
            mMethods.push_back(method->describe());
        started->set_value(Status{});
    }
    std::unique_lock lock(mMutex);
    SinkRefs keep;  // emptied only while unlocked
    while (!mStopping) {
        const std::uint64_t wakesSeen = mWakeCount;
        std::optional<Clock::time_point> nextDeadline;
        pollClients(Clock::now(), nextDeadline, keep);
        for (const std::uint64_t gone : std::exchange(mDeparted, {}))
            mRenderer->renderer->depart(gone);
        const std::uint64_t blockedBefore = mScheduler.framesBlocked();
        FrameScheduler::Choice choice = mScheduler.next(Clock::now());
        mMetrics.framesDropped += mScheduler.framesBlocked() - blockedBefore;
        if (choice.work) {
            renderChosen(*choice.work, lock, keep);
            continue;
        }
        if (choice.wakeAt && (!nextDeadline || *choice.wakeAt < *nextDeadline))
            nextDeadline = choice.wakeAt;
        if (!keep.empty()) {
            lock.unlock();
            keep.clear();
            lock.lock();
        }
        // Anything that arrived since this pass began (counted in
        // mWakeCount) means another pass at once.
        const auto woken = [&] { return mStopping || mWakeCount != wakesSeen; };
        if (nextDeadline)
            mWake.wait_until(lock, *nextDeadline, woken);
        else
            mWake.wait_for(lock, std::chrono::milliseconds(500), woken);
    }
    lock.unlock();
    keep.clear();
    mRenderer->renderer.reset();
    mRenderer->context.releaseCurrent();
}

void RenderService::pollClients(Clock::time_point now,
                                std::optional<Clock::time_point>& nextDeadline, SinkRefs& keep) {
    for (auto& [id, client] : mClients) {
        Client& c = *client;
        // Viewers whose window reopened catch up with the latest frame.
        feedViewers(c, keep);
        if (c.waitTask == 0 || c.waitSource == nullptr) continue;
        auto sink = c.sink.lock();
        if (!sink) continue;
        keep.push_back(sink);
        pollBackgroundTask(c, *sink, now, nextDeadline, keep);
    }
}

void RenderService::renderChosen(const WorkItem& item, std::unique_lock<std::mutex>& lock,
                                 SinkRefs& keep) {
    auto it = mClients.find(item.session);
    std::shared_ptr<Client> client = it == mClients.end() ? nullptr : it->second;
    // A frame begins afresh (a frame in slices that the scheduler dropped is
    // dropped here too), or goes on with the slices it began.
    if (client && item.slice == 0 && client->sliced) dropSliced(*client);
    const bool drawable = item.slice == 0 ? client && client->state && client->state->volume
                                          : client && continuesSlices(*client, item);
    if (!drawable || client->sink.expired()) {
        if (client) dropSliced(*client);
        mScheduler.finished(item, Clock::duration::zero(), {}, Clock::now());
        return;
    }
    // A frame in slices draws the state and request it began with.
    const SlicedFrame* sliced = client->sliced.get();
    ViewState state = sliced ? sliced->state : *client->state;
    Request request = sliced ? sliced->request : Request{};
    if (!sliced) {
        request.kind = item.kind;
        request.screenshot = item.screenshot;
        request.seq = item.seq;
        request.pass = item.pass;
        request.stateAt = client->stateAt;
        request.stateNumber = client->stateNumber;
        request.admissionScale = item.scale;
        // A client that asked for lossless interactive frames (raw, PNG)
        // gets exactly those pixels: adaptation shrinks lossy streams only.
        if (protocol::isLossy(client->state->quality.encoding))
            request.link = client->adaptation.choice();
    }
    const auto start = Clock::now();
    if (request.interactive() && item.slice == 0)
        client->timings.queueWaitUs.add(clampedMicros(start - request.stateAt));
    lock.unlock();
    keep.clear();
    Outcome outcome;
    // A frame that throws (std::bad_alloc from a huge scene, say) fails for
    // its session alone; the thread goes on with the others.
    try {
        outcome = renderOne(client, request, state, item);
    } catch (const std::exception& e) {
        dropSliced(*client);
        reportRenderException(*client, request.seq, e.what());
    } catch (...) {
        dropSliced(*client);
        reportRenderException(*client, request.seq, "unknown exception");
    }
    const auto end = Clock::now();
    lock.lock();
    client->timings.sliceUs.add(clampedMicros(end - start));
    if (outcome.partial && client->sliced) client->sliced->renderTime += end - start;
    if (outcome.rendered && !outcome.partial) {
        noteTaskWait(*client, outcome.pendingTask, request.seq, keep);
        client->timings.renderUs.add(clampedMicros(end - start + outcome.earlierSlices));
        ++client->timings.framesRendered;
    }
    mScheduler.finished(item, end - start,
                        {outcome.rendered, outcome.progressive, outcome.converged, outcome.partial,
                         outcome.pixelSamples, outcome.inputCost},
                        end);
}

bool RenderService::continuesSlices(const Client& client, const WorkItem& item) const {
    const SlicedFrame* sliced = client.sliced.get();
    return sliced != nullptr && sliced->kind == item.kind && sliced->version == item.version;
}

void RenderService::reportRenderException(Client& client, std::uint32_t seq,
                                          const char* what) noexcept {
    try {
        spdlog::error("render: {}", what);
        auto sink = client.sink.lock();
        if (!sink) return;
        protocol::ErrorMessage error;
        error.seq = seq;
        error.code = protocol::ErrorCode::Internal;
        error.message = std::string("the frame failed: ") + what;
        sink->deliverMessage(error);
    } catch (...) {
        // Out of memory even for the report: the session learns nothing, the
        // render thread survives.
    }
}

namespace {

std::chrono::nanoseconds fromMs(double ms) {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(ms * 1e6));
}

double pixelsOf(const Frame& frame) {
    return static_cast<double>(frame.width) * static_cast<double>(frame.height);
}

// The samples of a ray through the whole volume at the scene's step: the
// cap's measure of a pixel's work (security.max_pixel_samples_per_s).
double raySamples(const Scene& scene) {
    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    const double diagonal = glm::length(glm::dvec3(scene.volume->dims) * spacing) / minSpacing;
    return std::max(1.0, diagonal / std::max(1e-3, static_cast<double>(scene.settings.stepVoxels)));
}

// The step between a ray's samples of all its passes together, in voxels:
// the slice cost model's measure of a pixel's work. A method that refines
// stills draws passFactor times the passes (RenderSettings::passFactor), so
// a screenshot's samples are that much closer; without it the first slices
// of a 4-pass screenshot were planned at a quarter of their cost.
double samplingStep(const Scene& scene, bool passesMultiplied) {
    const double step = scene.settings.stepVoxels;
    return passesMultiplied ? step / std::max(1, scene.settings.passFactor) : step;
}

// Whether the method that drew `frame` can refine a still: its jittered
// passes follow passOffset and are multiplied by passFactor (stat
// stillRefinable, RaycastPass.h).
bool refinesStills(const Frame& frame) {
    return frame.stats.contains("stillRefinable");
}

// Passes an idle still is refined over (set_quality still_passes); a frame
// that is `oneFrame` (interactive, request_still, screenshot) has one.
int stillPassesOf(bool oneFrame, const ViewState& state) {
    if (oneFrame) return 1;
    return static_cast<int>(
        std::clamp<std::uint32_t>(state.quality.stillPasses, 1, protocol::MAX_STILL_PASSES));
}

// Progressive passes within which paging that resumes restarts the still's
// refinement (renderOne).
constexpr int STILL_RESTART_PASSES = 64;

// The pass of the idle still's refinement that progressive pass `pass` is,
// for a refinement that began at pass `begins`; 0 before it began.
int stillPassOf(std::optional<int> begins, int pass) {
    return begins ? std::max(0, pass - *begins) : 0;
}

// Pass `pass` of a still refined over `passes` frames: `frame` becomes the
// mean of the passes so far (StillAccumulation.h), and the progress sent
// before it says how many. The pass number alone ends the refinement
// (fraction 1 on pass passes-1), so a mean that had to start over (a frame
// of another size) cannot keep it going.
protocol::Progress refineStill(StillAccumulation& still, Frame& frame, int pass, int passes) {
    const int summed = still.add(frame.rgba, frame.width, frame.height, pass);
    const bool last = pass + 1 >= passes;
    protocol::Progress progress;
    progress.samples = static_cast<std::uint64_t>(summed);
    progress.fraction = last ? 1.0 : static_cast<double>(pass + 1) / passes;
    progress.message = last ? "converged" : "refining";
    if (last) still.release();
    return progress;
}

}  // namespace

// What a frame in slices draws, fixed by its first slice.
std::unique_ptr<RenderService::SlicedFrame> RenderService::beginSliced(const WorkItem& item,
                                                                       const Request& request,
                                                                       const ViewState& state,
                                                                       const Scene& scene) {
    auto sliced = std::make_unique<SlicedFrame>();
    sliced->kind = item.kind;
    sliced->version = item.version;
    sliced->request = request;
    sliced->state = state;
    sliced->frameIndex = scene.settings.frameIndex;
    return sliced;
}

Result<Frame> RenderService::drawSlice(Client& client, Scene& scene, const Request& request,
                                       const ViewState& state, const WorkItem& item,
                                       Outcome& outcome) {
    Renderer& renderer = *mRenderer->renderer;
    const RenderMethod* method = renderer.findMethod(scene.method);
    if (method != nullptr && !method->supportsTiles() && method->supportsSweeps())
        return drawSweep(client, scene, request, state, item, outcome);
    const int rowBegin = client.sliced ? client.sliced->rowsDone : 0;
    const int rowsLeft = scene.viewport.y - rowBegin;
    const int rows = method != nullptr && method->supportsTiles()
                         ? sliceRows(client.sliceCost, scene.viewport.x, rowsLeft,
                                     samplingStep(scene, client.passesMultiplied), mSliceBudget)
                         : rowsLeft;
    if (!client.sliced && rows >= rowsLeft) {  // the whole frame fits one slice
        auto frame = renderer.render(scene, client.id);
        if (frame) noteSliceCost(client, scene, *frame, outcome);
        return frame;
    }
    scene.rows = {rowBegin, rowBegin + rows};
    auto band = renderer.render(scene, client.id);
    if (!band || band->width != scene.viewport.x || band->height != rows) {
        client.sliced.reset();
        if (!band) return band.error();
        return makeError("RenderService: a band of the wrong size");
    }
    noteSliceCost(client, scene, *band, outcome);
    if (!client.sliced) {
        auto sliced = beginSliced(item, request, state, scene);
        sliced->frame.width = scene.viewport.x;
        sliced->frame.height = scene.viewport.y;
        sliced->frame.rgba.resize(static_cast<std::size_t>(scene.viewport.x) *
                                  static_cast<std::size_t>(scene.viewport.y) * 4);
        client.sliced = std::move(sliced);
    }
    SlicedFrame& sliced = *client.sliced;
    Frame& whole = sliced.frame;
    std::copy(band->rgba.begin(), band->rgba.end(),
              whole.rgba.begin() + static_cast<std::ptrdiff_t>(rowBegin) * scene.viewport.x * 4);
    whole.gpuMs += band->gpuMs;
    whole.wallMs += band->wallMs;
    whole.structureBytes = band->structureBytes;
    whole.structures = std::move(band->structures);
    whole.stats = std::move(band->stats);
    whole.stats["slices"] = static_cast<double>(item.slice + 1);
    if (band->pendingTask) whole.pendingTask = band->pendingTask;
    sliced.rowsDone += rows;
    if (sliced.rowsDone < scene.viewport.y) return Frame{};  // height 0: rows left
    Frame done = std::move(whole);
    outcome.earlierSlices = sliced.renderTime;
    client.sliced.reset();
    return done;
}

// A frame or band drawn: the cost model learns from it at the samples it
// took, and the pixel-sample cap is charged them.
void RenderService::noteSliceCost(Client& client, const Scene& scene, const Frame& drawn,
                                  Outcome& outcome) {
    client.passesMultiplied = refinesStills(drawn);
    const double step = samplingStep(scene, client.passesMultiplied);
    // A pass that only advanced a structure's build drew no rows.
    if (drawn.stats.contains("structureOnly")) {
        outcome.pixelSamples = 0.0;
        return;
    }
    // Time spent on a structure's build in steps is not the rows' cost.
    const auto build = drawn.stats.find("buildStepMs");
    const double buildMs = build != drawn.stats.end() ? build->second : 0.0;
    client.sliceCost.add(fromMs(std::max(drawn.wallMs - buildMs, 0.0)), pixelsOf(drawn), step);
    outcome.pixelSamples = pixelsOf(drawn) * raySamples(scene) * scene.settings.stepVoxels / step;
}

void RenderService::dropSliced(Client& client) {
    client.sliced.reset();
    mRenderer->renderer->forget(client.id);
}

Result<Frame> RenderService::drawSweep(Client& client, Scene& scene, const Request& request,
                                       const ViewState& state, const WorkItem& item,
                                       Outcome& outcome) {
    // The bands per slice are chosen when the sweep begins and kept.
    const int first = client.sliced ? client.sliced->stepsDone : 0;
    const int bands = client.sliced ? client.sliced->sweepBands
                                    : sweepBands(client.sweepCost, scene.viewport.x,
                                                 scene.viewport.y, mSliceBudget);
    const double pixels = static_cast<double>(scene.viewport.x) * scene.viewport.y / bands;
    scene.sweep = {first, sweepSteps(client.sweepCost, pixels, mSliceBudget), bands};
    auto frame = mRenderer->renderer->render(scene, client.id);
    if (!frame) {
        dropSliced(client);
        return frame;
    }
    const double steps = frame->stats["sweepSteps"];
    const double done = frame->stats["sweepDone"];
    const double drawn = done - first;
    if (drawn > 0.0) client.sweepCost.add(fromMs(frame->wallMs), pixels * drawn, 1.0);
    // The cap's charge: the frame's pixel-samples, by the share of its steps.
    outcome.pixelSamples = pixels * bands * raySamples(scene) * (steps > 0.0 ? drawn / steps : 1.0);
    if (frame->height > 0) {  // the range that ends the sweep: the frame
        if (client.sliced) outcome.earlierSlices = client.sliced->renderTime;
        client.sliced.reset();
        return frame;
    }
    if (!(drawn > 0.0)) {  // no progress: never a frame that goes on forever
        dropSliced(client);
        return makeError("RenderService: a range of the sweep drew nothing");
    }
    if (!client.sliced) client.sliced = beginSliced(item, request, state, scene);
    client.sliced->stepsDone = static_cast<int>(done);
    client.sliced->sweepBands = bands;
    return Frame{};  // height 0: steps left
}

RenderService::Outcome RenderService::renderOne(const std::shared_ptr<Client>& client,
                                                const Request& request, const ViewState& state,
                                                const WorkItem& item) {
    Outcome outcome;
    auto sink = client->sink.lock();
    if (!sink) return outcome;
    Scene scene;
    scene.volume = state.volume;
    scene.volumeId = state.volumeId;
    scene.bricked = state.bricked;
    scene.labels = state.labels;
    scene.labelsId = state.labelsId;
    scene.transferFunction = state.transferFunction;
    scene.camera = state.camera;
    scene.light = lightFrom(state.light, state.camera);
    scene.method = state.method;
    scene.meshes = state.meshes;
    scene.planeOutlines = state.planeOutlines;
    if (const RenderMethod* method = mRenderer->renderer->findMethod(state.method)) {
        for (const auto& [name, value] : state.parameters.items())
            if (Status st = scene.parameters.setFromJson(method->parameters(), name, value); !st)
                spdlog::warn("parameter {}: {}", name, st.message());
        fitBandsToBudget(method->parameters(), scene.parameters, client->bandCost, mSliceBudget);
    }
    // Interactive frames change their jitter with every input, so the
    // sampling pattern does not freeze into visible banding while the user
    // moves. The seed counts the session's states, not frames rendered nor
    // message seqs (acks take seqs too): the same inputs give the same pixels
    // however the renders fell (a loaded server renders a final frame, and
    // the client acks its passes, between two inputs). Final frames use one
    // fixed pattern, so stills and screenshots are reproducible and their
    // checksums comparable.
    if (client->sliced)
        scene.settings.frameIndex = client->sliced->frameIndex;  // every band alike
    else
        scene.settings.frameIndex = request.interactive() ? request.stateNumber : 0;
    // Interactive frames interleave four ray starts over each 2x2 block and
    // are resolved before encoding: each pixel the mean of four strata, not
    // one white-noise sample, at the cost of a 3x3 tent's blur while the user
    // moves (the idle still is sharp), and a half to a third of the bytes
    // (docs/streaming.md).
    scene.settings.interleavedJitter = request.interactive();
    // An idle still is refined over still_passes frames, each a further
    // stratum of the jittered ray starts (StillAccumulation.h). A method
    // that pages (a bricked volume) refines once its paging has converged:
    // its still's passes count from there (stillPassOf). Only the passes
    // that go on from the still's mean move.
    const int stillPasses = stillPassesOf(request.interactive() || request.still(), state);
    // (A screenshot or request_still, one pass, leaves a refinement alone.)
    if (request.pass == 0 && stillPasses > 1) client->stillBegins.reset();
    const int stillPass = stillPassOf(client->stillBegins, request.pass);
    if (stillPass > 0 && stillPass < stillPasses && client->still.passes() == stillPass)
        scene.settings.passOffset = static_cast<float>(stillPass) / static_cast<float>(stillPasses);
    // A screenshot is what the refined still reaches, drawn at once (in
    // bounded slices like any long frame), so that two screenshots of one
    // state are the same pixels however far the refinement had got.
    if (request.screenshot) scene.settings.passFactor = stillPassesOf(false, state);
    // Structures that take long (a fine light volume) are built over the
    // session's frames, so that they never hold the render thread: half a
    // slice per interactive turn, which draws rows too, a slice per final
    // one, whose passes mostly only build; a still or screenshot waits.
    if (!request.still() && mSliceBudget > Clock::duration::zero())
        scene.settings.structureBudgetMs =
            (request.interactive() ? 0.5f : 1.0f) *
            std::chrono::duration<float, std::milli>(mSliceBudget).count();
    // still_quality 1 means one sample per voxel; interactive frames take
    // half the samples on a reduced grid.
    const float finalStep = static_cast<float>(1.0 / state.quality.stillQuality);
    glm::ivec2 size = state.viewport;
    if (request.interactive()) {
        // Under load the scheduler may lower a heavy session's scale further.
        const double scale =
            state.quality.interactiveScale * request.admissionScale * request.link.scaleFactor;
        size.x = std::max(1, static_cast<int>(std::lround(size.x * scale)));
        size.y = std::max(1, static_cast<int>(std::lround(size.y * scale)));
        scene.settings.stepVoxels = std::min(4.0f, finalStep * 2.0f);
    } else {
        scene.settings.stepVoxels = finalStep;
    }
    scene.viewport = size;
    // Later passes in the middle of a batch are kept back (below): a method
    // that bands its batches need not draw or read back their image.
    scene.imageOnBatchEnd = !request.interactive() && !request.still() && request.pass > 0;
    auto frame = drawSlice(*client, scene, request, state, item, outcome);
    mMetrics.gpuMemoryBytes = mRenderer->renderer->cache().totalBytes();
    mMetrics.structureCache.publish(mRenderer->renderer->cache().stats());
    if (!frame) {
        spdlog::warn("render failed: {}", frame.message());
        // The client learns why no frame comes (e.g. meshes with a method
        // that cannot draw them); a still is always answered.
        if (request.still() || frame.message() != client->lastRenderError) {
            protocol::ErrorMessage error;
            error.seq = request.seq;
            error.code = protocol::ErrorCode::BadState;
            error.message = "the scene cannot be rendered: " + frame.message();
            sink->deliverMessage(error);
            client->lastRenderError = frame.message();
        }
        return outcome;
    }
    client->lastRenderError.clear();
    outcome.rendered = true;
    if (frame->height == 0) {  // a slice: rows left to draw
        outcome.partial = true;
        return outcome;
    }
    if (const double steps = bandSteps(frame->stats); steps > 0.0)
        client->bandCost.add(fromMs(frame->wallMs), steps, 1.0);
    outcome.inputCost = inputCostOf(frame->stats, fromMs(frame->wallMs));
    outcome.pendingTask = frame->pendingTask;
    ++mMetrics.framesRendered;
    mMetrics.renderTime.add(static_cast<std::uint64_t>(frame->wallMs * 1000.0));

    // A progressive method reports how far its accumulation got.
    std::optional<protocol::Progress> progress = request.interactive() || request.still()
                                                     ? std::nullopt
                                                     : progressiveProgress(frame->stats, outcome);
    // A paging method whose pages are all in (converged) hands on to the
    // still's refinement; a method without progress of its own at once.
    // Paging that goes on after a complete frame (the pool found room for
    // a finer level) starts the still's passes over from the next one, in
    // the first STILL_RESTART_PASSES passes: a pool that never settles
    // ends its refinement by the pass count, on a mean of fewer passes.
    const bool refinable = stillPasses > 1 && refinesStills(*frame);
    if (refinable && progress && !outcome.converged && request.pass < STILL_RESTART_PASSES)
        client->stillBegins.reset();
    if (refinable && (!progress || outcome.converged)) {
        if (!client->stillBegins) client->stillBegins = request.pass;
        const int pass = stillPassOf(client->stillBegins, request.pass);
        progress = refineStill(client->still, *frame, pass, stillPasses);
        outcome.progressive = true;
        outcome.converged = pass + 1 >= stillPasses;
        // On a link the adaptation has lowered (its interactive frames did
        // not fit the target latency) the still's middle passes are drawn
        // and summed but not sent: each is a lossless frame (0.7 to 1 MB at
        // 1070x859 on the demo CT) that the next input's frame would queue
        // behind. The first pass still comes at once and the converged
        // mean last, two frames instead of still_passes.
        if (request.link.level > 0 && pass > 0 && !outcome.converged) return outcome;
    }
    if (progress) {
        // A pass in the middle of a batch drawn in bands (some rows one batch
        // ahead) is kept back, but for the first of an accumulation: a 4096^2
        // reference sent after each band paid a full readback and PNG per band.
        const auto complete = frame->stats.find("batchComplete");
        const bool midBatch = complete != frame->stats.end() && complete->second == 0.0;
        if (request.pass == 0) client->progressiveSent = 0;
        if (frame->rgba.empty() || (request.pass > 0 && midBatch && !outcome.converged)) {
            reportBuildProgress(*client, *sink, frame->stats, *progress);
            return outcome;
        }
    }
    if (frame->rgba.empty()) return outcome;  // drawn without an image (Scene::imageOnBatchEnd)

    std::optional<std::uint32_t> frameId;
    {
        std::lock_guard lock(mMutex);
        frameId = mScheduler.reserveFrame(client->id);
    }
    // The scheduler chose this frame with a slot free and only this thread
    // takes the owner's slots, so this is a bug guard, not flow control.
    if (!frameId) return outcome;
    auto job = std::make_shared<Job>();
    job->client = client;
    job->frameId = *frameId;
    protocol::FrameHeader& h = job->header;
    h.frameId = job->frameId;
    h.inputSeq = request.seq;
    h.width = static_cast<std::uint32_t>(frame->width);
    h.height = static_cast<std::uint32_t>(frame->height);
    h.encoding = request.screenshot ? protocol::Encoding::Png : state.quality.encoding;
    // Video is for motion: the idle still is lossless (PROTOCOL.md 5.1).
    if (h.encoding == protocol::Encoding::H264 && !request.interactive())
        h.encoding = protocol::Encoding::Png;
    h.flags = request.interactive() ? protocol::FRAME_INTERACTIVE : protocol::FRAME_FINAL;
    if (request.screenshot) h.flags |= protocol::FRAME_SCREENSHOT;

    if (progress) {
        h.flags = protocol::FRAME_PROGRESSIVE;
        if (outcome.converged) h.flags |= protocol::FRAME_FINAL;
        // Passes count the frames sent (PROTOCOL.md "Progressive frames").
        h.pass = client->progressiveSent++;
        h.passCount = outcome.converged ? client->progressiveSent : std::uint16_t{0};
        job->progress = progress;
    }
    h.renderUs = static_cast<std::uint32_t>(std::max(frame->gpuMs, frame->wallMs) * 1000.0);
    // The link's cap binds interactive frames only: a final frame is one
    // frame, worth its bytes.
    job->jpegQuality = static_cast<int>(state.quality.jpegQuality);
    if (request.interactive())
        job->jpegQuality = std::min(job->jpegQuality, request.link.jpegQualityCap);
    job->videoBitrateFactor = request.link.videoBitrateFactor;
    job->interactive = request.interactive();
    job->stateAt = request.stateAt;
    job->frame = std::move(*frame);
    // A PNG costs 10 to 100 times a JPEG's encode: lossless interactive
    // frames go to the background lane with the stills, so they never hold
    // up another session's JPEG nor, where the GPU is the CPU (llvmpipe),
    // take the render thread's cores at full priority.
    const WorkKind lane = request.interactive() && h.encoding == protocol::Encoding::Png
                              ? WorkKind::Final
                              : request.kind;
    mEncoders->submit(client->id, static_cast<int>(lane),
                      [this, job](FrameEncoder& encoder) { encodeJob(*job, encoder); });
    return outcome;
}

// A pass that only advanced a structure's build sends no frame; the
// client hears how far the build got, at most every BUILD_PROGRESS_PERIOD.
void RenderService::reportBuildProgress(Client& client, FrameSink& sink,
                                        const std::map<std::string, double>& stats,
                                        const protocol::Progress& progress) {
    constexpr auto BUILD_PROGRESS_PERIOD = std::chrono::milliseconds(250);
    if (!stats.contains("buildProgress")) return;
    const auto now = Clock::now();
    if (now - client.buildProgressSent < BUILD_PROGRESS_PERIOD) return;
    client.buildProgressSent = now;
    sink.deliverMessage(progress);
}

std::optional<protocol::Progress> RenderService::progressiveProgress(
    const std::map<std::string, double>& stats, Outcome& outcome) const {
    const auto samples = stats.find("samples");
    if (samples == stats.end()) return std::nullopt;  // not a progressive method
    outcome.progressive = true;
    // The worst pixel decides: a mean over the image is dominated by empty
    // background that never varies.
    const auto error = stats.find("standard_error_max");
    const auto methodDone = stats.find("converged");
    const auto count = static_cast<std::uint64_t>(samples->second);
    outcome.converged = (methodDone != stats.end() && methodDone->second >= 1.0) ||
                        count >= mOptions.progressiveMaxSamples ||
                        (error != stats.end() && error->second <= mOptions.progressiveTargetError);
    protocol::Progress progress;
    progress.taskId = 0;
    progress.message = outcome.converged ? "converged" : "refining";
    progress.samples = count;
    // A frame drawn with a stand-in while a structure is built in steps
    // (lightvol's preview, a gradient taken on the fly): the fraction is
    // the build's.
    if (const auto build = stats.find("buildProgress");
        build != stats.end() && !outcome.converged) {
        const auto preview = stats.find("lightvolPreview");
        const bool lighting = preview != stats.end() && preview->second >= 1.0;
        progress.message = lighting || !stats.contains("gradientBuildProgress")
                               ? "building lighting"
                               : "building gradients";
        progress.fraction = std::clamp(build->second, 0.0, 0.999);
        if (error != stats.end()) progress.standardError = error->second;
        return progress;
    }
    if (error != stats.end()) progress.standardError = error->second;
    const double cap =
        static_cast<double>(std::max<std::uint64_t>(mOptions.progressiveMaxSamples, 1));
    progress.fraction = outcome.converged ? 1.0 : std::min(1.0, static_cast<double>(count) / cap);
    return progress;
}

Result<std::vector<std::uint8_t>> RenderService::encodeVideo(Job& job) {
    auto packet = job.client->video.encode(job.frame.rgba, job.frame.width, job.frame.height,
                                           job.videoBitrateFactor);
    if (!packet) return packet.error();
    if (packet->keyframe) job.header.flags |= protocol::FRAME_KEYFRAME;
    return std::move(packet->bytes);
}

// A viewer without h264 must not get the owner's video: it gets the same
// picture as JPEG, encoded only while such a viewer watches.
void RenderService::addJpegCopy(const Job& job, FrameEncoder& encoder, EncodedFrame& kept) {
    if (job.header.encoding != protocol::Encoding::H264) return;
    {
        std::lock_guard lock(mMutex);
        const auto& viewers = job.client->viewers;
        if (std::none_of(viewers.begin(), viewers.end(),
                         [](const Client::Viewer& v) { return !v.decodesVideo; }))
            return;
    }
    const auto start = Clock::now();
    const auto& f = job.frame;
    auto jpeg =
        encoder.encode(f.rgba, f.width, f.height, protocol::Encoding::Jpeg, job.jpegQuality);
    if (!jpeg) {
        spdlog::warn("jpeg copy for viewers failed: {}", jpeg.message());
        return;
    }
    protocol::FrameHeader h = job.header;
    h.encoding = protocol::Encoding::Jpeg;
    h.flags &= static_cast<std::uint8_t>(~protocol::FRAME_KEYFRAME);
    h.encodeUs = static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count());
    kept.jpegHeader = h;
    kept.jpegPayload = std::move(*jpeg);
}

void RenderService::encodeJob(Job& job, FrameEncoder& encoder) {
    auto sink = job.client->sink.lock();
    if (!sink) return;
    FrameBytes bytes;
    std::shared_ptr<EncodedFrame> kept;
    std::uint32_t encodeUs = 0;
    try {
        const auto start = Clock::now();
        // A frame drawn with interleaved jitter says so in its stats. Resolved
        // on the encoder's thread, not the renderer's: the next frame draws
        // meanwhile. Its time counts as the encode's.
        if (job.frame.stats.contains("interleavedJitter"))
            resolveInterleavedJitter(job.frame.rgba, job.frame.width, job.frame.height);
        const auto& f = job.frame;
        auto payload =
            job.header.encoding == protocol::Encoding::H264
                ? encodeVideo(job)
                : encoder.encode(f.rgba, f.width, f.height, job.header.encoding, job.jpegQuality);
        const auto us =
            std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count();
        if (payload) {
            mMetrics.encodeTime.add(static_cast<std::uint64_t>(us));
            job.header.encodeUs = static_cast<std::uint32_t>(us);
            encodeUs = job.header.encodeUs;
            if (!protocol::isLossy(job.header.encoding)) {
                job.header.flags |= protocol::FRAME_CHECKSUM;
                job.header.checksum = protocol::crc32(f.rgba);
            }
            bytes = std::make_shared<const std::vector<std::uint8_t>>(
                protocol::encodeFrame(job.header, *payload));
            kept = std::make_shared<EncodedFrame>();
            kept->header = job.header;
            kept->payload = std::move(*payload);
            kept->progress = job.progress;
            addJpegCopy(job, encoder, *kept);
        } else {
            spdlog::warn("encode failed: {}", payload.message());
        }
    } catch (const std::exception& e) {
        spdlog::error("encode: {}", e.what());
    }
    if (bytes && job.progress) {
        protocol::Progress progress = *job.progress;
        progress.frameId = job.frameId;
        sink->deliverProgressiveFrame(job.frameId, std::move(bytes), std::move(progress));
    } else {
        sink->deliverFrame(job.frameId, std::move(bytes));
    }
    const auto delivered = Clock::now();
    SinkRefs keep;  // declared first: released after the lock
    std::lock_guard clientsLock(mMutex);
    Client& c = *job.client;
    if (!kept) return;
    c.timings.encodeUs.add(encodeUs);
    if (job.interactive) c.timings.latencyUs.add(clampedMicros(delivered - job.stateAt));
    c.link.onSent(job.frameId, kept->payload.size() + kept->header.headerSize, delivered,
                  job.interactive ? delivered - job.stateAt : Clock::duration::zero(),
                  job.interactive);
    kept->serial = c.nextSerial++;
    c.lastFrame = std::move(kept);
    feedViewers(c, keep);
}

}  // namespace obscura
