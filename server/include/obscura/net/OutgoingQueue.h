#pragma once
// A connection's outgoing messages: shared immutable buffers, written one at
// a time from the front. Its byte cap bounds what a peer that does not read
// can make the server hold: frames waiting behind the one being written are
// stale and go first (their window slots reopen for newer ones); text
// (replies) is never dropped, and text alone over the cap means the peer
// must go.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace obscura {

using SharedBytes = std::shared_ptr<const std::vector<std::uint8_t>>;
// The flow-control window slot a frame holds, opaque to the connection: it
// only hands it back when the frame will never be sent.
using FrameSlot = std::uint64_t;

class OutgoingQueue {
  public:
    struct Message {
        std::shared_ptr<const std::string> text;  // one of the two
        SharedBytes binary;
        FrameSlot slot = 0;  // binary: the window slot it holds
        std::size_t size() const { return text ? text->size() : binary->size(); }
    };
    enum class Push { Queued, OverCap };

    explicit OutgoingQueue(std::uint64_t capBytes) : mCap(capBytes) {}

    // Frames dropped to make room are appended to `dropped` (their slots).
    // OverCap: text that does not fit even without the waiting frames; it
    // was not queued.
    Push push(Message message, std::vector<FrameSlot>& dropped);
    // Drops every frame behind the front (which may be being written).
    void dropWaitingFrames(std::vector<FrameSlot>& dropped);

    bool empty() const { return mQueue.empty(); }
    std::size_t size() const { return mQueue.size(); }
    const Message& front() const { return mQueue.front(); }
    void pop();

  private:
    std::uint64_t mCap;
    std::deque<Message> mQueue;
    std::uint64_t mTextBytes = 0;
    std::uint64_t mFrameBytes = 0;
};

}  // namespace obscura
