#include "render/bricks/BrickLoader.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "obscura/render/BrickedVolume.h"
#include "render/bricks/BrickAddress.h"

namespace obscura {

BrickLoader::BrickLoader(std::shared_ptr<BrickedVolume> volume, int threads, std::size_t maxPending)
    : mVolume(std::move(volume)), mMaxPending(std::max<std::size_t>(maxPending, 1)) {
    for (int i = 0; i < std::clamp(threads, 1, 16); ++i) mThreads.emplace_back([this] { run(); });
}

BrickLoader::~BrickLoader() {
    {
        std::lock_guard lock(mMutex);
        mStop = true;
    }
    mWake.notify_all();
    for (std::thread& t : mThreads) t.join();
}

std::size_t BrickLoader::request(std::span<const std::uint64_t> bricks) {
    std::size_t taken = 0;
    {
        std::lock_guard lock(mMutex);
        for (std::uint64_t b : bricks) {
            if (mPending.size() >= mMaxPending) break;
            if (!mPending.insert(b).second) continue;
            mQueue.push_back(b);
            ++taken;
        }
    }
    if (taken > 0) mWake.notify_all();
    return taken;
}

std::vector<LoadedBrick> BrickLoader::takeReady(std::size_t max) {
    std::lock_guard lock(mMutex);
    std::vector<LoadedBrick> out;
    while (!mReady.empty() && out.size() < max) {
        mPending.erase(mReady.front().index);
        out.push_back(std::move(mReady.front()));
        mReady.pop_front();
    }
    return out;
}

std::size_t BrickLoader::pending() const {
    std::lock_guard lock(mMutex);
    return mPending.size();
}

std::uint64_t BrickLoader::failures() const {
    std::lock_guard lock(mMutex);
    return mFailures;
}

std::uint64_t BrickLoader::loaded() const {
    std::lock_guard lock(mMutex);
    return mLoaded;
}

void BrickLoader::run() noexcept {
    std::unique_lock lock(mMutex);
    while (true) {
        mWake.wait(lock, [this] { return mStop || !mQueue.empty(); });
        if (mStop) return;
        const std::uint64_t index = mQueue.front();
        mQueue.pop_front();
        lock.unlock();
        Result<BrickData> data = makeError("BrickLoader: not loaded");
        try {
            const BrickAddress a = brickAddress(mVolume->geometry(), index);
            data = mVolume->cache().brick(a.level, a.brick);
        } catch (const std::exception& e) {
            data = makeError(std::string("BrickLoader: ") + e.what());
        } catch (...) {
            data = makeError("BrickLoader: unknown exception");
        }
        lock.lock();
        if (data) {
            mReady.push_back({index, std::move(*data)});
            ++mLoaded;
        } else {
            spdlog::warn("brick {}: {}", index, data.message());
            mPending.erase(index);
            ++mFailures;
        }
    }
}

}  // namespace obscura
