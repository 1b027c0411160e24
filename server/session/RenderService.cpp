#include "obscura/session/RenderService.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "obscura/encode/FrameEncoder.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/render/Renderer.h"
#include "render/lhist/LhistStore.h"

namespace obscura {

namespace {

using Clock = std::chrono::steady_clock;

glm::vec3 toVec(const protocol::Vec3& v) {
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// Camera-space light vectors follow the camera: x right, y up, -z forward.
Light worldLight(const protocol::SetLight& in, const Camera& camera) {
    Light light;
    light.color = toVec(in.color);
    light.intensity = static_cast<float>(in.intensity);
    const bool cameraSpace = in.space == protocol::LightSpace::Camera;
    auto toWorld = [&](glm::vec3 v) {
        return camera.right() * v.x + camera.trueUp() * v.y - camera.forward() * v.z;
    };
    if (in.kind == protocol::LightKind::Directional) {
        const glm::vec3 d = toVec(in.direction);
        if (cameraSpace && d == glm::vec3(0.0f, 0.0f, -1.0f)) {
            light.type = LightType::Headlight;
        } else {
            light.type = LightType::Directional;
            light.direction = glm::normalize(cameraSpace ? toWorld(d) : d);
        }
    } else {
        light.type = LightType::Point;
        const glm::vec3 p = toVec(in.position);
        light.position = cameraSpace ? camera.eye + toWorld(p) : p;
    }
    return light;
}

}  // namespace

// An encoded frame kept for the session's viewers: they get copies with
// their own frame ids.
struct RenderService::EncodedFrame {
    std::uint64_t serial = 0;  // per session, increasing
    protocol::FrameHeader header;
    std::vector<std::uint8_t> payload;
    std::optional<protocol::Progress> progress;
};

struct RenderService::Client {
    struct Viewer {
        std::uint64_t clientId = 0;
        std::weak_ptr<FrameSink> sink;
        std::uint64_t sentSerial = 0;  // the last EncodedFrame it was sent
        std::string shareToken;        // the token it joined with
    };

    std::uint64_t id = 0;  // the requester of its background work (LhistStore)
    std::weak_ptr<FrameSink> sink;
    std::optional<ViewState> state;
    std::uint32_t seq = 0;
    std::uint64_t version = 0;       // bumped by every update
    std::uint64_t shownVersion = 0;  // last version rendered at any quality
    std::uint64_t finalVersion = 0;  // last version rendered at full quality
    bool dropCounted = false;        // the window blocked this version already
    Clock::time_point lastUpdate{};
    // When the last interactive frame finished: the idle period runs from
    // whichever is later, so a render slower than idleMs is not followed by
    // a final frame before the client could react to it.
    Clock::time_point lastInteractive{};
    std::optional<std::pair<std::uint32_t, bool>> still;  // seq, screenshot
    std::uint32_t frameIndex = 0;
    // The last render failure this client was told about (render thread
    // only), so a scene that cannot be drawn gives one error, not one per
    // input, until it renders again.
    std::string lastRenderError;
    // Progressive refinement of `version`: more passes wanted, and the next
    // pass number (both reset by every update).
    bool refining = false;
    std::uint16_t pass = 0;
    // Shared sessions: who watches this one, or whom this one watches.
    std::vector<Viewer> viewers;
    std::uint64_t watching = 0;
    std::shared_ptr<const EncodedFrame> lastFrame;
    std::uint64_t nextSerial = 1;
    // The lhist preprocessing task its frames wait for (0: none), the input
    // that started the wait, when its progress was last sent, the last task
    // whose failure this client was told about, the task it cancelled last,
    // and whether it was told that the job queue refused its request.
    std::uint32_t lhistTask = 0;
    std::uint32_t lhistSeq = 0;
    Clock::time_point lhistReported{};
    std::uint32_t lhistFailureReported = 0;
    std::uint32_t lhistCancelled = 0;
    bool lhistRefusalReported = false;
};

// What the loop asks renderOne for, decided under the lock.
struct RenderService::Request {
    bool interactive = false;
    bool still = false;  // request_still or screenshot: one frame, no refinement
    bool screenshot = false;
    std::uint32_t seq = 0;
    std::uint16_t pass = 0;
};

struct RenderService::Outcome {
    bool rendered = false;
    bool progressive = false;  // the method reported a sample count
    bool converged = false;
    std::optional<LhistAvailability> pendingTask;  // the frame's lhist wait
};

struct RenderService::Job {
    std::shared_ptr<Client> client;
    std::uint32_t frameId = 0;
    protocol::FrameHeader header;
    Frame frame;
    int jpegQuality = 85;
    std::optional<protocol::Progress> progress;
};

class RenderService::RendererHolder {
  public:
    EglContext context;
    std::unique_ptr<Renderer> renderer;
};

RenderService::RenderService(RenderServiceOptions options, ServerMetrics& metrics)
    : mOptions(std::move(options)), mMetrics(metrics) {
    LhistStoreOptions lhist;
    lhist.background = true;
    // Leave a core to the render thread (llvmpipe renders on the CPU).
    lhist.threads = static_cast<int>(std::max(2u, std::thread::hardware_concurrency()) - 1);
    lhist.cacheDirectory = mOptions.lhistCacheDirectory.empty()
                               ? LhistStore::defaultCacheDirectory()
                               : mOptions.lhistCacheDirectory;
    lhist.cacheMaxBytes = mOptions.lhistCacheMaxBytes;
    lhist.jobs.workers = mOptions.maxBackgroundJobs;
    lhist.jobs.maxQueued = mOptions.maxQueuedJobs;
    lhist.jobs.onCountsChanged = [&metrics = mMetrics](std::size_t queued, std::size_t running) {
        metrics.backgroundJobsQueued = queued;
        metrics.backgroundJobsRunning = running;
    };
    mLhistStore = std::make_shared<LhistStore>(std::move(lhist));
}

RenderService::~RenderService() {
    stop();
}

Status RenderService::start() {
    std::promise<Status> started;
    auto future = started.get_future();
    mEncodeThread = std::thread([this] { encodeLoop(); });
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
    {
        std::lock_guard lock(mEncodeMutex);
        mEncodeStopping = true;
    }
    mEncodeWake.notify_all();
    if (mEncodeThread.joinable()) mEncodeThread.join();
}

std::uint64_t RenderService::addClient(std::weak_ptr<FrameSink> sink) {
    std::lock_guard lock(mMutex);
    const std::uint64_t id = mNextClient++;
    auto client = std::make_shared<Client>();
    client->id = id;
    client->sink = std::move(sink);
    mClients.emplace(id, std::move(client));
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
    mLhistStore->release(client);
    mClients.erase(it);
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
    const std::string& shareToken) {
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
    owner->viewers.push_back({viewer, self->second->sink, 0, shareToken});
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
        keep.push_back(sink);
        if (sink->framesInFlight() >= mOptions.maxFramesInFlight) continue;
        // A viewer behind gets only the newest frame once its window opens.
        protocol::FrameHeader header = frame.header;
        header.frameId = sink->reserveFrame();
        auto bytes = std::make_shared<const std::vector<std::uint8_t>>(
            protocol::encodeFrame(header, frame.payload));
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
        Client& c = *it->second;
        c.state = std::move(state);
        c.seq = seq;
        ++c.version;
        c.dropCounted = false;
        c.lastUpdate = Clock::now();
        c.refining = false;
        c.pass = 0;
        ++mWakeCount;
    }
    mWake.notify_all();
}

void RenderService::requestStill(std::uint64_t client, std::uint32_t seq, bool screenshot) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end()) return;
        it->second->still = std::make_pair(seq, screenshot);
        ++mWakeCount;
    }
    mWake.notify_all();
}

bool RenderService::cancelTask(std::uint64_t client, std::uint32_t taskId) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end() || taskId == 0 || it->second->lhistTask != taskId) return false;
        // This session stops waiting; the job stops unless others wait.
        if (!mLhistStore->cancel(taskId, client)) return false;
        it->second->lhistCancelled = taskId;  // the loop reports it at once
        ++mWakeCount;
    }
    mWake.notify_all();
    spdlog::info("lhist task {}: a client cancelled its wait", taskId);
    return true;
}

void RenderService::noteLhistWait(Client& c, const std::optional<LhistAvailability>& pending,
                                  std::uint32_t seq, SinkRefs& keep) {
    if (!pending) {
        // Ready, or another method now: it waits for no job any more.
        c.lhistTask = 0;
        c.lhistRefusalReported = false;
        mLhistStore->release(c.id);
        return;
    }
    if (pending->refused) {
        // The job queue is full: nothing started; a later frame asks again.
        c.lhistTask = 0;
        if (c.lhistRefusalReported) return;
        c.lhistRefusalReported = true;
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
    c.lhistRefusalReported = false;
    if (!pending->failed) {
        if (c.lhistTask != pending->taskId) {
            c.lhistTask = pending->taskId;
            c.lhistSeq = seq;
            c.lhistReported = {};  // report at once
            c.lhistCancelled = 0;  // waits again, maybe for a job it left before
            ++mWakeCount;
        }
        return;
    }
    // Cancelled or failed before this client heard of it: tell it once.
    c.lhistTask = 0;
    if (c.lhistFailureReported == pending->taskId) return;
    c.lhistFailureReported = pending->taskId;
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
    // The owner gets an error that invites it to change an lhist parameter;
    // a viewer cannot, so it learns of the end as progress instead:
    // fraction 1 (no more progress comes) and what happened.
    // The job may run on for other sessions after this one cancelled.
    const auto status = mLhistStore->task(taskId);
    const bool cancelled = taskId == c.lhistCancelled ||
                           (status && status->state == LhistTaskStatus::State::Cancelled);
    protocol::Progress progress;
    progress.taskId = taskId;
    progress.fraction = 1.0;
    progress.message = cancelled ? std::string("lhist preprocessing: cancelled")
                       : status
                           ? status->message
                           : std::string("lhist preprocessing ended");  // an old task, forgotten
    progress.message += "; frames use the method's plain shading";
    deliverToViewers(c, progress, keep);
}

void RenderService::pollLhistTask(Client& c, FrameSink& sink, Clock::time_point now,
                                  std::optional<Clock::time_point>& nextDeadline, SinkRefs& keep) {
    constexpr auto PERIOD = std::chrono::milliseconds(250);
    if (c.lhistTask == c.lhistCancelled) {
        // cancel_task: this session's wait ended, whatever the job does.
        protocol::ErrorMessage error;
        error.seq = c.lhistSeq;
        error.code = protocol::ErrorCode::BadState;
        error.message =
            LhistStore::cancelledMessage(c.lhistTask) + "; frames use the method's plain shading";
        sink.deliverMessage(error);
        tellViewersTaskEnded(c, c.lhistTask, keep);
        c.lhistFailureReported = c.lhistTask;
        c.lhistTask = 0;
        return;
    }
    auto status = mLhistStore->task(c.lhistTask);
    const bool running = status && status->state == LhistTaskStatus::State::Running;
    if (running && now < c.lhistReported + PERIOD) {
        const auto due = c.lhistReported + PERIOD;
        if (!nextDeadline || due < *nextDeadline) nextDeadline = due;
        return;
    }
    c.lhistReported = now;
    if (!status) {
        c.lhistTask = 0;
        return;
    }
    protocol::Progress progress;
    progress.seq = c.lhistSeq;
    progress.taskId = c.lhistTask;
    switch (status->state) {
        case LhistTaskStatus::State::Running:
            progress.fraction = std::clamp(status->fraction, 0.0, 0.999);
            progress.message = "lhist preprocessing: " + status->message;
            sink.deliverMessage(progress);
            deliverToViewers(c, progress, keep);
            if (!nextDeadline || now + PERIOD < *nextDeadline) nextDeadline = now + PERIOD;
            return;
        case LhistTaskStatus::State::Done:
            progress.fraction = 1.0;
            progress.message = "lhist preprocessing: done";
            sink.deliverMessage(progress);
            deliverToViewers(c, progress, keep);
            // Draw the state again, now with the preprocessing.
            c.finalVersion = 0;
            break;
        case LhistTaskStatus::State::Failed:
        case LhistTaskStatus::State::Cancelled: {
            protocol::ErrorMessage error;
            error.seq = c.lhistSeq;
            error.code = status->state == LhistTaskStatus::State::Cancelled
                             ? protocol::ErrorCode::BadState
                             : protocol::ErrorCode::Internal;
            error.message = status->message + "; frames use the method's plain shading";
            sink.deliverMessage(error);
            tellViewersTaskEnded(c, c.lhistTask, keep);
            c.lhistFailureReported = c.lhistTask;
            break;
        }
    }
    c.lhistTask = 0;
}

void RenderService::wake() {
    {
        std::lock_guard lock(mMutex);
        ++mWakeCount;
    }
    mWake.notify_all();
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
        mRenderer->renderer->setLhistStore(mLhistStore);
        mMetrics.structureCache.publish(mRenderer->renderer->cache().stats());  // the budget
        mGpuDescription = mRenderer->context.describe();
        for (const auto& method : mRenderer->renderer->methods())
            mMethods.push_back(method->describe());
        started->set_value(Status{});
    }
    const auto idle = std::chrono::milliseconds(mOptions.idleMs);
    std::unique_lock lock(mMutex);
    SinkRefs keep;  // emptied only while unlocked
    while (!mStopping) {
        // One pass over the sessions, one frame at most each, so a busy
        // session (or a long refinement) cannot starve the others.
        const std::uint64_t wakesSeen = mWakeCount;
        bool rendered = false;
        std::optional<Clock::time_point> nextDeadline;
        std::vector<std::pair<std::uint64_t, std::shared_ptr<Client>>> clients(mClients.begin(),
                                                                               mClients.end());
        for (auto& [id, client] : clients) {
            Client& c = *client;
            // Viewers whose window reopened catch up with the latest frame.
            feedViewers(c, keep);
            if (!c.state || !c.state->volume) continue;
            auto sink = c.sink.lock();
            if (!sink) continue;
            keep.push_back(sink);
            const auto now = Clock::now();
            if (c.lhistTask != 0) pollLhistTask(c, *sink, now, nextDeadline, keep);
            const auto quietSince = std::max(c.lastUpdate, c.lastInteractive);
            const bool idleNow = now - quietSince >= idle;
            const bool wantsStill = c.still.has_value();
            const bool wantsInteractive = c.version != c.shownVersion;
            const bool wantsFinal = !wantsInteractive && c.finalVersion != c.version;
            const bool wantsRefinement = !wantsInteractive && !wantsFinal && c.refining;
            if (wantsFinal && !idleNow) {
                const auto due = quietSince + idle;
                if (!nextDeadline || due < *nextDeadline) nextDeadline = due;
            }
            if (!wantsStill && !wantsInteractive && !(wantsFinal && idleNow) && !wantsRefinement)
                continue;
            if (sink->framesInFlight() >= mOptions.maxFramesInFlight) {
                // A slow client: the state waits (and is replaced by newer
                // ones) until a slot opens; count it once per version.
                // Refinement just pauses: fewer passes reach a slow client.
                if (wantsInteractive && !c.dropCounted) {
                    c.dropCounted = true;
                    ++mMetrics.framesDropped;
                }
                continue;
            }
            ViewState state = *c.state;
            Request request;
            request.seq = c.seq;
            if (wantsStill) {
                std::tie(request.seq, request.screenshot) = *c.still;
                request.seq = std::max(request.seq, c.seq);
                request.still = true;
                c.still.reset();
            } else {
                request.interactive = wantsInteractive;
                if (!request.interactive) {
                    c.finalVersion = c.version;
                    request.pass = c.pass;
                }
            }
            c.shownVersion = c.version;
            const std::uint64_t version = c.version;
            lock.unlock();
            sink.reset();
            keep.clear();
            Outcome outcome;
            // A frame that throws (std::bad_alloc from a huge scene, say)
            // fails for its session alone; the thread goes on with the others.
            try {
                outcome = renderOne(client, request, state);
            } catch (const std::exception& e) {
                reportRenderException(*client, request.seq, e.what());
            } catch (...) {
                reportRenderException(*client, request.seq, "unknown exception");
            }
            rendered = true;
            lock.lock();
            if (mStopping) break;
            // Unless an input arrived meanwhile (which restarts it), a
            // progressive full-quality pass asks for the next one.
            if (request.interactive) c.lastInteractive = Clock::now();
            if (outcome.rendered) noteLhistWait(c, outcome.pendingTask, request.seq, keep);
            if (!request.interactive && !request.still && c.version == version) {
                c.refining = outcome.rendered && outcome.progressive && !outcome.converged;
                if (c.refining) c.pass = static_cast<std::uint16_t>(request.pass + 1);
            }
        }
        if (mStopping) break;
        if (rendered) continue;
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

RenderService::Outcome RenderService::renderOne(const std::shared_ptr<Client>& client,
                                                const Request& request, const ViewState& state) {
    Outcome outcome;
    auto sink = client->sink.lock();
    if (!sink) return outcome;
    Scene scene;
    scene.volume = state.volume;
    scene.volumeId = state.volumeId;
    scene.labels = state.labels;
    scene.labelsId = state.labelsId;
    scene.transferFunction = state.transferFunction;
    scene.camera = state.camera;
    scene.light = worldLight(state.light, state.camera);
    scene.method = state.method;
    scene.meshes = state.meshes;
    if (const RenderMethod* method = mRenderer->renderer->findMethod(state.method)) {
        for (const auto& [name, value] : state.parameters.items())
            if (Status st = scene.parameters.setFromJson(method->parameters(), name, value); !st)
                spdlog::warn("parameter {}: {}", name, st.message());
    }
    // Render thread only (the loop runs one renderOne at a time). Interactive
    // frames change their jitter every frame, so the sampling pattern does not
    // freeze into visible banding while the user moves; final frames use one
    // fixed pattern, so the same state always gives the same pixels (stills
    // and screenshots are reproducible, checksums comparable).
    scene.settings.frameIndex = request.interactive ? ++client->frameIndex : 0;
    // still_quality 1 means one sample per voxel; interactive frames take
    // half the samples on a reduced grid.
    const float finalStep = static_cast<float>(1.0 / state.quality.stillQuality);
    glm::ivec2 size = state.viewport;
    if (request.interactive) {
        const double scale = state.quality.interactiveScale;
        size.x = std::max(1, static_cast<int>(std::lround(size.x * scale)));
        size.y = std::max(1, static_cast<int>(std::lround(size.y * scale)));
        scene.settings.stepVoxels = std::min(4.0f, finalStep * 2.0f);
    } else {
        scene.settings.stepVoxels = finalStep;
    }
    scene.viewport = size;
    auto frame = mRenderer->renderer->render(scene, client->id);
    mMetrics.gpuMemoryBytes = mRenderer->renderer->cache().totalBytes();
    mMetrics.structureCache.publish(mRenderer->renderer->cache().stats());
    if (!frame) {
        spdlog::warn("render failed: {}", frame.message());
        // The client learns why no frame comes (e.g. meshes with a method
        // that cannot draw them); a still is always answered.
        if (request.still || frame.message() != client->lastRenderError) {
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
    outcome.pendingTask = frame->pendingTask;
    ++mMetrics.framesRendered;
    mMetrics.renderTime.add(static_cast<std::uint64_t>(frame->wallMs * 1000.0));

    auto job = std::make_unique<Job>();
    job->client = client;
    job->frameId = sink->reserveFrame();
    protocol::FrameHeader& h = job->header;
    h.frameId = job->frameId;
    h.inputSeq = request.seq;
    h.width = static_cast<std::uint32_t>(frame->width);
    h.height = static_cast<std::uint32_t>(frame->height);
    h.encoding = request.screenshot ? protocol::Encoding::Png : state.quality.encoding;
    h.flags = request.interactive ? protocol::FRAME_INTERACTIVE : protocol::FRAME_FINAL;
    if (request.screenshot) h.flags |= protocol::FRAME_SCREENSHOT;

    // A progressive method reports how far its accumulation got.
    const auto& stats = frame->stats;
    const auto samples = stats.find("samples");
    if (!request.interactive && !request.still && samples != stats.end()) {
        outcome.progressive = true;
        // The worst pixel decides: a mean over the image is dominated by
        // empty background that never varies.
        const auto error = stats.find("standard_error_max");
        const auto methodDone = stats.find("converged");
        const auto count = static_cast<std::uint64_t>(samples->second);
        outcome.converged =
            (methodDone != stats.end() && methodDone->second >= 1.0) ||
            count >= mOptions.progressiveMaxSamples ||
            (error != stats.end() && error->second <= mOptions.progressiveTargetError);
        h.flags = protocol::FRAME_PROGRESSIVE;
        if (outcome.converged) h.flags |= protocol::FRAME_FINAL;
        h.pass = request.pass;
        h.passCount = outcome.converged ? static_cast<std::uint16_t>(request.pass + 1) : 0;
        protocol::Progress progress;
        progress.taskId = 0;
        progress.message = outcome.converged ? "converged" : "refining";
        progress.samples = count;
        if (error != stats.end()) progress.standardError = error->second;
        const double cap =
            static_cast<double>(std::max<std::uint64_t>(mOptions.progressiveMaxSamples, 1));
        progress.fraction =
            outcome.converged ? 1.0 : std::min(1.0, static_cast<double>(count) / cap);
        job->progress = progress;
    }
    h.renderUs = static_cast<std::uint32_t>(std::max(frame->gpuMs, frame->wallMs) * 1000.0);
    job->jpegQuality = static_cast<int>(state.quality.jpegQuality);
    job->frame = std::move(*frame);
    {
        std::lock_guard lock(mEncodeMutex);
        mEncodeQueue.push_back(std::move(job));
    }
    mEncodeWake.notify_one();
    return outcome;
}

void RenderService::encodeLoop() {
    FrameEncoder encoder;
    std::unique_lock lock(mEncodeMutex);
    while (true) {
        mEncodeWake.wait(lock, [&] { return mEncodeStopping || !mEncodeQueue.empty(); });
        if (mEncodeQueue.empty()) break;
        std::unique_ptr<Job> job = std::move(mEncodeQueue.front());
        mEncodeQueue.pop_front();
        lock.unlock();
        auto sink = job->client->sink.lock();
        if (sink) {
            FrameBytes bytes;
            std::shared_ptr<EncodedFrame> kept;
            try {
                const auto start = Clock::now();
                const auto& f = job->frame;
                auto payload = encoder.encode(f.rgba, f.width, f.height, job->header.encoding,
                                              job->jpegQuality);
                const auto us =
                    std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start)
                        .count();
                if (payload) {
                    mMetrics.encodeTime.add(static_cast<std::uint64_t>(us));
                    job->header.encodeUs = static_cast<std::uint32_t>(us);
                    if (job->header.encoding != protocol::Encoding::Jpeg) {
                        job->header.flags |= protocol::FRAME_CHECKSUM;
                        job->header.checksum = protocol::crc32(f.rgba);
                    }
                    bytes = std::make_shared<const std::vector<std::uint8_t>>(
                        protocol::encodeFrame(job->header, *payload));
                    kept = std::make_shared<EncodedFrame>();
                    kept->header = job->header;
                    kept->payload = std::move(*payload);
                    kept->progress = job->progress;
                } else {
                    spdlog::warn("encode failed: {}", payload.message());
                }
            } catch (const std::exception& e) {
                spdlog::error("encode: {}", e.what());
            }
            if (bytes && job->progress) {
                protocol::Progress progress = *job->progress;
                progress.frameId = job->frameId;
                sink->deliverProgressiveFrame(job->frameId, std::move(bytes), std::move(progress));
            } else {
                sink->deliverFrame(job->frameId, std::move(bytes));
            }
            if (kept) {
                SinkRefs keep;
                std::lock_guard clientsLock(mMutex);
                Client& c = *job->client;
                kept->serial = c.nextSerial++;
                c.lastFrame = std::move(kept);
                feedViewers(c, keep);
            }
        }
        lock.lock();
    }
}

}  // namespace obscura
