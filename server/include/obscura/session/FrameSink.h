#pragma once
// What the render service sees of a session: a flow-control window and a way
// to hand over encoded frames. Implemented by WebSocketSession.
#include <cstdint>
#include <memory>
#include <vector>

namespace obscura {

using FrameBytes = std::shared_ptr<const std::vector<std::uint8_t>>;

class FrameSink {
  public:
    virtual ~FrameSink() = default;
    // Render thread: frames reserved (rendered or on their way) and not yet
    // acknowledged.
    virtual std::uint32_t framesInFlight() const = 0;
    // Render thread: takes a slot in the window and returns the frame id.
    virtual std::uint32_t reserveFrame() = 0;
    // Encode worker: the finished frame message; thread-safe (posts to the
    // session's strand). Null bytes mean encoding failed and free the slot.
    virtual void deliverFrame(std::uint32_t frameId, FrameBytes bytes) = 0;
};

}  // namespace obscura
