#pragma once
// The one render thread: owns the EGL context and the Renderer (all GL calls
// happen there). Sessions submit their latest ViewState; the thread keeps
// only the newest per session (latest wins). What it draws next, and for
// whom, is the FrameScheduler's choice: interactive frames of any session
// first, render time shared fairly, each session within its flow-control
// window (FrameScheduler.h). Encoding happens on the EncoderPool's workers.
//
// Progressive methods (those whose frames report "samples") keep refining
// an idle session, one bounded pass per turn, until converged
// (PROTOCOL.md "Progressive frames"). Viewers of a session (join_session)
// get copies of its frames, each within its own window, and of its
// background task progress.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "obscura/encode/EncoderPool.h"
#include "obscura/encode/VideoEncoder.h"
#include "obscura/gpu/EglContext.h"
#include "obscura/net/ServerMetrics.h"
#include "obscura/protocol/ErrorCode.h"
#include "obscura/protocol/Expected.h"
#include "obscura/render/BackgroundTasks.h"
#include "obscura/render/RenderLimits.h"
#include "obscura/session/FrameScheduler.h"
#include "obscura/session/FrameSink.h"
#include "obscura/session/SessionTimings.h"
#include "obscura/session/ViewState.h"
#include "obscura/util/Result.h"

namespace obscura {

struct RenderServiceOptions {
    EglOptions egl;
    int idleMs = 150;
    std::uint32_t maxFramesInFlight = 2;
    int encodeWorkers = 0;  // config `encode_workers`; 0: EncoderPool::defaultWorkers()
    // config `interactive_budget_ms`: FrameScheduler's admission threshold.
    int interactiveBudgetMs = 50;
    // config `slice_budget_ms`: the render time one slice of a long frame
    // may take (FrameScheduler.h rule 5). 0: the default, 30 ms on a
    // software rasteriser (about one 512^2 phong frame on llvmpipe) and 8 ms
    // on a GPU; negative: frames are never sliced.
    int sliceBudgetMs = 0;
    // config `security.max_pixel_samples_per_s`: each session's cap on
    // pixels times ray samples (through the whole volume at the frame's step)
    // drawn per second; 0: none. The default binds only on fast GPUs: about
    // six 4096^2 frames of 1000 samples a ray per second.
    double maxPixelSamplesPerSecond = 1e11;
    std::size_t cacheBudgetBytes = std::size_t{1} << 30;
    // config `target_latency_ms`: the input-to-frame latency each session's
    // link adaptation keeps interactive frames under (LinkAdaptation.h);
    // 0: off, frames always at the client's own quality.
    double targetLatencyMs = 150.0;
    RenderLimits renderLimits;  // frameTimeout: config `frame_timeout_ms`
    // Progressive refinement stops once the largest per-pixel standard
    // error (RGB in [0,1]; 0.01 is 2.5 8-bit levels) is below this, or at
    // this many samples.
    double progressiveTargetError = 0.01;
    std::uint64_t progressiveMaxSamples = 1024;
    // The methods' background preprocessing (obscura/render/BackgroundTasks.h):
    // its disk caches (config `lhist_cache_dir`, `lhist_cache_max_mb`), jobs
    // running at once (`max_background_jobs`: a quarter of the cores, at
    // least one) and waiting for a worker (`max_queued_jobs`); requests
    // beyond them are refused (too_large). The service runs it in the
    // background, a core short of all for each job.
    BackgroundServiceOptions background = defaultBackground();
    // Each session's H.264 encoder (config video_*, docs/server.md).
    VideoSettings video;

    static BackgroundServiceOptions defaultBackground() {
        BackgroundServiceOptions options;
        options.jobs.workers =
            static_cast<int>(std::max(1u, std::thread::hardware_concurrency() / 4));
        options.jobs.maxQueued = 4;
        return options;
    }
};

struct Scene;
struct Frame;

class RenderService {
  public:
    RenderService(RenderServiceOptions options, ServerMetrics& metrics);
    ~RenderService();
    RenderService(const RenderService&) = delete;
    RenderService& operator=(const RenderService&) = delete;

    // Starts the render and encode threads; returns once the GL context
    // exists (or failed to).
    Status start();
    void stop();

    // Fixed after start(): the GL renderer string and the methods' describe().
    const std::string& gpuDescription() const { return mGpuDescription; }
    const nlohmann::json& methods() const { return mMethods; }

    std::uint64_t addClient(std::weak_ptr<FrameSink> sink);
    void removeClient(std::uint64_t client);
    // The state as of input `seq`; replaces any state not yet rendered.
    void update(std::uint64_t client, ViewState state, std::uint32_t seq);
    // A final frame of the current state; `screenshot` forces PNG + checksum.
    // False: this client has a still waiting already.
    bool requestStill(std::uint64_t client, std::uint32_t seq, bool screenshot);
    // The client read every frame up to `frameId` (frame_ack): window slots
    // open. `held`: how long the client says it held that frame (held_ms).
    void acknowledge(std::uint64_t client, std::uint32_t frameId,
                     std::chrono::microseconds held = std::chrono::microseconds::zero());
    // Frame `frameId` will never reach the client (dropped, or the session
    // is closing): its slot opens.
    void release(std::uint64_t client, std::uint32_t frameId);
    // Video (request_keyframe): the client's next h264 frame is an IDR.
    void requestKeyframe(std::uint64_t client);
    // cancel_task: this client stops waiting for the background task
    // `taskId` its frames wait for (a method's preprocessing); the job stops unless another
    // session waits for it too. False when the client waits for no such
    // task (not_found). The client then gets an error and frames with the
    // method's fallback shading, until it asks for other parameters.
    bool cancelTask(std::uint64_t client, std::uint32_t taskId);

    // The client's own recent timings (get_stats); nothing for an unknown client.
    // Any thread: a round trip of the session's connection (its ping),
    // for the link estimate.
    void noteRoundTrip(std::uint64_t client, std::chrono::microseconds rtt);
    std::optional<protocol::SessionStats> sessionStats(std::uint64_t client) const;
    // Per-session series for /metrics (Prometheus text), labelled by the
    // numeric client id (never the session id, which admits viewers).
    std::string sessionMetricsText() const;

    // Makes `viewer` watch the session named `sessionId`, admitted by
    // `shareToken`: it gets copies of that session's frames from now on (the
    // latest one at once), and the owner gets a viewer_event. Returns the
    // number of viewers; fails with not_found (no such session, or it is
    // itself a viewer) or too_large (already `maxViewers`). A viewer that
    // does not decode h264 (its hello.encodings) gets a JPEG copy of each of
    // the owner's h264 frames instead.
    protocol::Expected<std::uint32_t, protocol::ErrorCode> addViewer(
        const std::string& sessionId, std::uint64_t viewer, std::uint32_t maxViewers,
        const std::string& shareToken = {}, bool decodesVideo = false);
    // A copy of `progress` for each viewer of `owner` (without its seq): the
    // progress of work the session does itself, such as a pyramid build.
    void progressToViewers(std::uint64_t owner, const protocol::Progress& progress);
    // Ends the viewers of `owner` that joined with `shareToken` (their
    // sessions close with "share_revoked"); returns how many.
    std::uint32_t revokeShare(std::uint64_t owner, const std::string& shareToken);

  private:
    using Clock = std::chrono::steady_clock;
    struct Client;
    struct Job;
    struct Request;
    struct Outcome;
    struct EncodedFrame;
    struct SlicedFrame;
    // Sinks locked while mMutex is held are kept here and released only
    // after it is unlocked: dropping the last reference destroys the
    // session, whose destructor calls removeClient() (and takes mMutex).
    using SinkRefs = std::vector<std::shared_ptr<FrameSink>>;
    void renderLoop(std::promise<Status>* started);
    // mMutex held: viewers' catch-up frames and background task progress.
    void pollClients(Clock::time_point now, std::optional<Clock::time_point>& nextDeadline,
                     SinkRefs& keep);
    // mMutex held on entry and exit (released while rendering): draws the
    // scheduler's choice and reports it back.
    void renderChosen(const WorkItem& item, std::unique_lock<std::mutex>& lock, SinkRefs& keep);
    // An encoder worker: encodes and delivers one rendered frame.
    void encodeJob(Job& job, FrameEncoder& encoder);
    // An h264 frame's JPEG copy in `kept`, while a viewer without h264 watches.
    void addJpegCopy(const Job& job, FrameEncoder& encoder, EncodedFrame& kept);
    // Video (PROTOCOL.md 5.1): the job's frame through its client's stream;
    // and, mMutex held, a lost frame or a keyframe request restarting it.
    Result<std::vector<std::uint8_t>> encodeVideo(Job& job);
    void markStreamBroken(std::uint64_t client);
    Outcome renderOne(const std::shared_ptr<Client>& client, const Request& request,
                      const ViewState& state, const WorkItem& item);
    // Render thread: the next slice of the item's frame (FrameScheduler.h
    // rule 5), a band of rows sized by the slice planner, put together in
    // the client's SlicedFrame; the whole frame at once when it fits one
    // slice or its method draws no bands. The complete frame when its last
    // rows are drawn (outcome: the time of the slices before, and the
    // pixel-samples drawn now), else a frame of height 0.
    Result<Frame> drawSlice(Client& client, Scene& scene, const Request& request,
                            const ViewState& state, const WorkItem& item, Outcome& outcome);
    // Issue #16, frames of sweep methods (dos, mdos; Scene::sweep): the next
    // slice is a range of the sweep's steps sized by the planner
    // (sweepSteps), the renderer keeping the targets for the client between
    // turns; the frame when the range ends the sweep, else height 0.
    Result<Frame> drawSweep(Client& client, Scene& scene, const Request& request,
                            const ViewState& state, const WorkItem& item, Outcome& outcome);
    // The state of a frame in slices at its first slice (drawSlice, drawSweep).
    static std::unique_ptr<SlicedFrame> beginSliced(const WorkItem& item, const Request& request,
                                                    const ViewState& state, const Scene& scene);
    // A tile method's frame or band drawn: the client's slice cost model
    // learns it, and `outcome` is charged its pixel-samples.
    static void noteSliceCost(Client& client, const Scene& scene, const Frame& drawn,
                              Outcome& outcome);
    // Render thread: the client's frame in slices is dropped, and what the
    // renderer keeps for it (a sweep's targets) freed.
    void dropSliced(Client& client);
    // Sessions gone since the render thread last looked (under mMutex): the
    // render thread frees what the renderer keeps for them.
    std::vector<std::uint64_t> mDeparted;
    // A full-quality frame of a progressive method (its stats report
    // "samples"): whether it converged (in `outcome`) and the progress sent
    // before it; nothing for other methods.
    // The link estimate and adaptation choice of a session (under mMutex).
    static protocol::LinkStats linkStats(const Client& c);
    void reportBuildProgress(Client& client, FrameSink& sink,
                             const std::map<std::string, double>& stats,
                             const protocol::Progress& progress);
    std::optional<protocol::Progress> progressiveProgress(
        const std::map<std::string, double>& stats, Outcome& outcome) const;
    // Whether the client's frame in slices is the one `item` continues.
    bool continuesSlices(const Client& client, const WorkItem& item) const;
    // Render thread, unlocked: an exception of that client's frame becomes an
    // `internal` error to it (and a log line).
    void reportRenderException(Client& client, std::uint32_t seq, const char* what) noexcept;
    // mMutex held: sends the latest frame to the viewers that lack it and
    // have room in their window.
    void feedViewers(Client& client, SinkRefs& keep);
    // mMutex held: progress of the background task `client` waits for
    // (about 4 per second, to it and its viewers), and a fresh final frame
    // once it is done.
    void pollBackgroundTask(Client& client, FrameSink& sink, Clock::time_point now,
                            std::optional<Clock::time_point>& nextDeadline, SinkRefs& keep);
    // mMutex held: after a frame, whether it waited on (or found failed) a
    // background task.
    void noteTaskWait(Client& client, const std::optional<PendingTask>& pending, std::uint32_t seq,
                      SinkRefs& keep);
    // mMutex held: tells the owner how many viewers it has now.
    void tellOwnerViewers(Client& owner, protocol::ViewerChange change, SinkRefs& keep);
    // mMutex held: a copy of the owner's task progress for each viewer.
    void deliverToViewers(Client& client, const protocol::Progress& progress, SinkRefs& keep);
    // mMutex held: the viewers' notice that the task failed or was
    // cancelled, where the owner gets an error.
    void tellViewersTaskEnded(Client& client, std::uint32_t taskId, SinkRefs& keep);

    RenderServiceOptions mOptions;
    ServerMetrics& mMetrics;
    std::string mGpuDescription;
    nlohmann::json mMethods = nlohmann::json::array();

    mutable std::mutex mMutex;
    std::condition_variable mWake;
    bool mStopping = false;
    std::uint64_t mWakeCount = 0;  // bumped by every reason to run a pass
    std::uint64_t mNextClient = 1;
    std::map<std::uint64_t, std::shared_ptr<Client>> mClients;
    FrameScheduler mScheduler;  // under mMutex

    std::unique_ptr<EncoderPool> mEncoders;
    std::thread mRenderThread;
    class RendererHolder;
    std::unique_ptr<RendererHolder> mRenderer;      // render thread only
    std::chrono::nanoseconds mSliceBudget{0};       // set when the render thread starts
    std::shared_ptr<BackgroundServices> mServices;  // thread-safe, shared by all sessions
};

}  // namespace obscura
