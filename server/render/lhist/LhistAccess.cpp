#include "render/lhist/LhistAccess.h"

namespace obscura {

namespace {

PendingTask pendingTaskOf(LhistStore& store, const LhistAvailability& answer) {
    PendingTask task;
    task.source = &store;
    task.taskId = answer.taskId;
    task.fraction = answer.fraction;
    task.message = answer.message;
    task.failed = answer.failed;
    task.refused = answer.refused;
    return task;
}

LhistStore& synchronousStore() {
    // One memory-only store for every renderer without one.
    static LhistStore store([] {
        LhistStoreOptions options;
        options.logProgress = true;
        return options;
    }());
    return store;
}

}  // namespace

Result<LhistAvailability> lhistPreprocessing(RenderContext& context,
                                             const LhistParameters& parameters) {
    const BackgroundServices* services = context.backgroundServices();
    LhistStore* found = services ? services->find<LhistStore>() : nullptr;
    LhistStore& store = found ? *found : synchronousStore();
    auto answer = store.request(context.scene().volume, parameters, context.requester());
    if (!answer) return answer.error();
    if (answer->ready) return answer;
    context.notePendingTask(pendingTaskOf(store, *answer));
    LhistAvailability forMethod = *answer;
    forMethod.failed = false;
    return forMethod;
}

void addLhistStore(BackgroundServices& services, const BackgroundServiceOptions& options) {
    LhistStoreOptions lhist;
    lhist.background = options.background;
    lhist.jobs = options.jobs;
    lhist.threads = options.threadsPerJob;
    lhist.logProgress = options.logProgress;
    auto dir = options.cacheDirectories.find("lhist");
    lhist.cacheDirectory =
        dir != options.cacheDirectories.end() ? dir->second : LhistStore::defaultCacheDirectory();
    lhist.cacheMaxBytes = options.cacheMaxBytes;
    services.add(std::make_shared<LhistStore>(std::move(lhist)));
}

}  // namespace obscura
