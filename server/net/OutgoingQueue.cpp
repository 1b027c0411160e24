#include "obscura/net/OutgoingQueue.h"

#include <utility>

namespace obscura {

OutgoingQueue::Push OutgoingQueue::push(Message message, std::vector<FrameSlot>& dropped) {
    const std::uint64_t size = message.size();
    if (mTextBytes + mFrameBytes + size > mCap) dropWaitingFrames(dropped);
    if (!message.binary && mTextBytes + size > mCap) return Push::OverCap;
    (message.binary ? mFrameBytes : mTextBytes) += size;
    mQueue.push_back(std::move(message));
    return Push::Queued;
}

void OutgoingQueue::dropWaitingFrames(std::vector<FrameSlot>& dropped) {
    if (mQueue.size() <= 1) return;  // the front is being written
    for (auto it = mQueue.begin() + 1; it != mQueue.end();) {
        if (!it->binary) {
            ++it;
            continue;
        }
        mFrameBytes -= it->size();
        dropped.push_back(it->slot);
        it = mQueue.erase(it);
    }
}

void OutgoingQueue::pop() {
    const Message& front = mQueue.front();
    (front.binary ? mFrameBytes : mTextBytes) -= front.size();
    mQueue.pop_front();
}

}  // namespace obscura
