#pragma once
// Long work a frame can wait for (a method's preprocessing, run as
// background jobs), as the render core and the render service see it,
// whatever method started it. A method that finds its preprocessing not yet
// ready draws a fallback and records a PendingTask in its RenderContext; the
// render service reports the task's progress to the session, lets it cancel
// its wait, and draws the state again once the task is done. A method's own
// module implements BackgroundTaskSource (lhist: render/lhist/LhistStore.h)
// and is registered in BackgroundServices (render/BackgroundServices.cpp).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeindex>
#include <vector>

#include "obscura/util/BackgroundJobs.h"

namespace obscura {

enum class BackgroundTaskState { Running, Done, Failed, Cancelled };

struct BackgroundTaskStatus {
    BackgroundTaskState state = BackgroundTaskState::Running;
    std::uint32_t taskId = 0;
    double fraction = 0.0;
    std::string message;  // stage while running, the reason once failed
};

// Tasks of one kind. Thread-safe: the render thread and the sessions' strands
// call it. A requester (a session) waits for one task of a source at a time.
class BackgroundTaskSource {
  public:
    using Requester = BackgroundJobs::Owner;
    virtual ~BackgroundTaskSource() = default;
    // What its tasks compute, as messages name it ("lhist preprocessing").
    virtual std::string_view taskKind() const = 0;
    // Unknown (long forgotten) tasks: nullopt.
    virtual std::optional<BackgroundTaskStatus> taskStatus(std::uint32_t taskId) const = 0;
    // `requester` stops waiting for `taskId`; the task stops when no one
    // waits. False: it was not waiting for it.
    virtual bool cancel(std::uint32_t taskId, Requester requester) = 0;
    // `requester` waits for nothing of this source any more.
    virtual void release(Requester requester) = 0;
    // What a requester that cancelled `taskId` is told (how to start again).
    virtual std::string cancelledMessage(std::uint32_t taskId) const = 0;
};

// What a frame waited for (Frame::pendingTask): the method drew its fallback.
struct PendingTask {
    BackgroundTaskSource* source = nullptr;  // owned by the BackgroundServices
    std::uint32_t taskId = 0;
    double fraction = 0.0;
    std::string message;
    bool failed = false;   // cancelled or failed: the method draws the fallback on
    bool refused = false;  // with `failed`: the job queue was full, nothing started
};

// How a process runs its methods' background services.
struct BackgroundServiceOptions {
    // Work as background jobs, the frame drawing a fallback meanwhile (the
    // server); false: in the frame's own thread (CLI tools, GL tests).
    bool background = false;
    BackgroundJobsOptions jobs;  // background services: workers and queue
    int threadsPerJob = 0;       // 0: all cores
    bool logProgress = false;    // progress lines on stderr
    // Disk caches by service name ("lhist"): absent, the service's default
    // (defaultServiceCacheDirectory); an empty path, memory only.
    std::map<std::string, std::filesystem::path> cacheDirectories;
    std::uint64_t cacheMaxBytes = std::uint64_t{2048} << 20;  // per service; 0: no cap
};

// $XDG_CACHE_HOME/obscura/NAME, else ~/.cache/obscura/NAME (empty: neither set).
std::filesystem::path defaultServiceCacheDirectory(std::string_view name);

// The shared, thread-safe services of one process's methods, one per type.
class BackgroundServices {
  public:
    // Every method's service (render/BackgroundServices.cpp).
    static std::shared_ptr<BackgroundServices> create(const BackgroundServiceOptions& options);

    template <typename T>
    void add(std::shared_ptr<T> service) {
        if constexpr (std::is_base_of_v<BackgroundTaskSource, T>) mSources.push_back(service.get());
        mServices[std::type_index(typeid(T))] = std::move(service);
    }
    template <typename T>
    T* find() const {
        auto it = mServices.find(std::type_index(typeid(T)));
        return it == mServices.end() ? nullptr : static_cast<T*>(it->second.get());
    }
    // `requester` waits for nothing any more (its session ended).
    void releaseAll(BackgroundTaskSource::Requester requester) const {
        for (BackgroundTaskSource* source : mSources) source->release(requester);
    }

  private:
    std::map<std::type_index, std::shared_ptr<void>> mServices;
    std::vector<BackgroundTaskSource*> mSources;
};

}  // namespace obscura
