#pragma once
// The one render thread: owns the EGL context and the Renderer (all GL calls
// happen there). Sessions submit their latest ViewState; the thread keeps
// only the newest per session (latest wins), renders a reduced interactive
// frame while inputs arrive and a full-quality final frame once a session
// has been idle for `idleMs`, and respects each session's flow-control
// window. Encoding happens on a separate worker thread.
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

#include <nlohmann/json.hpp>

#include "obscura/gpu/EglContext.h"
#include "obscura/net/ServerMetrics.h"
#include "obscura/session/FrameSink.h"
#include "obscura/session/ViewState.h"
#include "obscura/util/Result.h"

namespace obscura {

struct RenderServiceOptions {
    EglOptions egl;
    int idleMs = 150;
    std::uint32_t maxFramesInFlight = 2;
    std::size_t cacheBudgetBytes = std::size_t{1} << 30;
};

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
    void requestStill(std::uint64_t client, std::uint32_t seq, bool screenshot);
    // A window slot opened (frame_ack).
    void wake();

  private:
    struct Client;
    struct Job;
    void renderLoop(std::promise<Status>* started);
    void encodeLoop();
    void renderOne(Client& client, bool interactive, bool screenshot, std::uint32_t seq,
                   const ViewState& state);

    RenderServiceOptions mOptions;
    ServerMetrics& mMetrics;
    std::string mGpuDescription;
    nlohmann::json mMethods = nlohmann::json::array();

    std::mutex mMutex;
    std::condition_variable mWake;
    bool mStopping = false;
    std::uint64_t mNextClient = 1;
    std::map<std::uint64_t, std::shared_ptr<Client>> mClients;

    std::mutex mEncodeMutex;
    std::condition_variable mEncodeWake;
    std::deque<std::unique_ptr<Job>> mEncodeQueue;
    bool mEncodeStopping = false;

    std::thread mRenderThread;
    std::thread mEncodeThread;
    class RendererHolder;
    std::unique_ptr<RendererHolder> mRenderer;  // render thread only
};

}  // namespace obscura
