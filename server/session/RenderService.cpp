#include "obscura/session/RenderService.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <spdlog/spdlog.h>

#include "obscura/encode/FrameEncoder.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/render/Renderer.h"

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

struct RenderService::Client {
    std::weak_ptr<FrameSink> sink;
    std::optional<ViewState> state;
    std::uint32_t seq = 0;
    std::uint64_t version = 0;       // bumped by every update
    std::uint64_t shownVersion = 0;  // last version rendered at any quality
    std::uint64_t finalVersion = 0;  // last version rendered at full quality
    bool dropCounted = false;        // the window blocked this version already
    Clock::time_point lastUpdate{};
    std::optional<std::pair<std::uint32_t, bool>> still;  // seq, screenshot
    std::uint32_t frameIndex = 0;
};

struct RenderService::Job {
    std::weak_ptr<FrameSink> sink;
    std::uint32_t frameId = 0;
    protocol::FrameHeader header;
    Frame frame;
    int jpegQuality = 85;
};

class RenderService::RendererHolder {
  public:
    EglContext context;
    std::unique_ptr<Renderer> renderer;
};

RenderService::RenderService(RenderServiceOptions options, ServerMetrics& metrics)
    : mOptions(std::move(options)), mMetrics(metrics) {}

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
    client->sink = std::move(sink);
    mClients.emplace(id, std::move(client));
    return id;
}

void RenderService::removeClient(std::uint64_t client) {
    std::lock_guard lock(mMutex);
    mClients.erase(client);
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
    }
    mWake.notify_all();
}

void RenderService::requestStill(std::uint64_t client, std::uint32_t seq, bool screenshot) {
    {
        std::lock_guard lock(mMutex);
        auto it = mClients.find(client);
        if (it == mClients.end()) return;
        it->second->still = std::make_pair(seq, screenshot);
    }
    mWake.notify_all();
}

void RenderService::wake() {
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
        mRenderer->renderer = std::make_unique<Renderer>(mOptions.cacheBudgetBytes);
        mGpuDescription = mRenderer->context.describe();
        for (const auto& method : mRenderer->renderer->methods())
            mMethods.push_back(method->describe());
        started->set_value(Status{});
    }
    const auto idle = std::chrono::milliseconds(mOptions.idleMs);
    std::unique_lock lock(mMutex);
    while (!mStopping) {
        // One pass over the sessions, one frame at most each, so a busy
        // session cannot starve the others.
        bool rendered = false;
        std::optional<Clock::time_point> nextDeadline;
        std::vector<std::pair<std::uint64_t, std::shared_ptr<Client>>> clients(mClients.begin(),
                                                                               mClients.end());
        for (auto& [id, client] : clients) {
            Client& c = *client;
            if (!c.state || !c.state->volume) continue;
            auto sink = c.sink.lock();
            if (!sink) continue;
            const auto now = Clock::now();
            const bool idleNow = now - c.lastUpdate >= idle;
            const bool wantsStill = c.still.has_value();
            const bool wantsInteractive = c.version != c.shownVersion;
            const bool wantsFinal = !wantsInteractive && c.finalVersion != c.version;
            if (wantsFinal && !idleNow) {
                const auto due = c.lastUpdate + idle;
                if (!nextDeadline || due < *nextDeadline) nextDeadline = due;
            }
            if (!wantsStill && !wantsInteractive && !(wantsFinal && idleNow)) continue;
            if (sink->framesInFlight() >= mOptions.maxFramesInFlight) {
                // A slow client: the state waits (and is replaced by newer
                // ones) until a slot opens; count it once per version.
                if (wantsInteractive && !c.dropCounted) {
                    c.dropCounted = true;
                    ++mMetrics.framesDropped;
                }
                continue;
            }
            ViewState state = *c.state;
            bool screenshot = false;
            std::uint32_t seq = c.seq;
            bool interactive = false;
            if (wantsStill) {
                std::tie(seq, screenshot) = *c.still;
                seq = std::max(seq, c.seq);
                c.still.reset();
            } else {
                interactive = wantsInteractive;
                if (!interactive) c.finalVersion = c.version;
            }
            c.shownVersion = c.version;
            lock.unlock();
            try {
                renderOne(c, interactive, screenshot, seq, state);
            } catch (const std::exception& e) {
                spdlog::error("render: {}", e.what());
            }
            rendered = true;
            lock.lock();
            if (mStopping) break;
        }
        if (mStopping) break;
        if (rendered) continue;
        if (nextDeadline)
            mWake.wait_until(lock, *nextDeadline);
        else
            mWake.wait_for(lock, std::chrono::milliseconds(500));
    }
    lock.unlock();
    mRenderer->renderer.reset();
    mRenderer->context.releaseCurrent();
}

void RenderService::renderOne(Client& client, bool interactive, bool screenshot, std::uint32_t seq,
                              const ViewState& state) {
    auto sink = client.sink.lock();
    if (!sink) return;
    Scene scene;
    scene.volume = state.volume;
    scene.volumeId = state.volumeId;
    scene.transferFunction = state.transferFunction;
    scene.camera = state.camera;
    scene.light = worldLight(state.light, state.camera);
    scene.method = state.method;
    if (const RenderMethod* method = mRenderer->renderer->findMethod(state.method)) {
        for (const auto& [name, value] : state.parameters.items())
            if (Status st = scene.parameters.setFromJson(method->parameters(), name, value); !st)
                spdlog::warn("parameter {}: {}", name, st.message());
    }
    scene.settings.frameIndex = client.frameIndex++;
    // still_quality 1 means one sample per voxel; interactive frames take
    // half the samples on a reduced grid.
    const float finalStep = static_cast<float>(1.0 / state.quality.stillQuality);
    glm::ivec2 size = state.viewport;
    if (interactive) {
        const double scale = state.quality.interactiveScale;
        size.x = std::max(1, static_cast<int>(std::lround(size.x * scale)));
        size.y = std::max(1, static_cast<int>(std::lround(size.y * scale)));
        scene.settings.stepVoxels = std::min(4.0f, finalStep * 2.0f);
    } else {
        scene.settings.stepVoxels = finalStep;
    }
    scene.viewport = size;
    auto frame = mRenderer->renderer->render(scene);
    mMetrics.gpuMemoryBytes = mRenderer->renderer->cache().totalBytes();
    if (!frame) {
        spdlog::warn("render failed: {}", frame.message());
        return;
    }
    ++mMetrics.framesRendered;
    mMetrics.renderTime.add(static_cast<std::uint64_t>(frame->wallMs * 1000.0));

    auto job = std::make_unique<Job>();
    job->sink = client.sink;
    job->frameId = sink->reserveFrame();
    protocol::FrameHeader& h = job->header;
    h.frameId = job->frameId;
    h.inputSeq = seq;
    h.width = static_cast<std::uint32_t>(frame->width);
    h.height = static_cast<std::uint32_t>(frame->height);
    h.encoding = screenshot ? protocol::Encoding::Png : state.quality.encoding;
    h.flags = interactive ? protocol::FRAME_INTERACTIVE : protocol::FRAME_FINAL;
    if (screenshot) h.flags |= protocol::FRAME_SCREENSHOT;
    h.renderUs = static_cast<std::uint32_t>(std::max(frame->gpuMs, frame->wallMs) * 1000.0);
    job->jpegQuality = static_cast<int>(state.quality.jpegQuality);
    job->frame = std::move(*frame);
    {
        std::lock_guard lock(mEncodeMutex);
        mEncodeQueue.push_back(std::move(job));
    }
    mEncodeWake.notify_one();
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
        auto sink = job->sink.lock();
        if (sink) {
            FrameBytes bytes;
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
                } else {
                    spdlog::warn("encode failed: {}", payload.message());
                }
            } catch (const std::exception& e) {
                spdlog::error("encode: {}", e.what());
            }
            sink->deliverFrame(job->frameId, std::move(bytes));
        }
        lock.lock();
    }
}

}  // namespace obscura
