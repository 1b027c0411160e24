#pragma once
// What the render service sees of a session: a way to hand over encoded
// frames and messages. (Its flow-control window lives in the render
// service's FrameScheduler.) Implemented by Session.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "obscura/protocol/ServerMessages.h"

namespace obscura {

using FrameBytes = std::shared_ptr<const std::vector<std::uint8_t>>;

class FrameSink {
  public:
    virtual ~FrameSink() = default;
    // Encode worker: the finished frame message; thread-safe (posts to the
    // session's strand). Null bytes mean encoding failed: the session
    // releases the frame's window slot.
    virtual void deliverFrame(std::uint32_t frameId, FrameBytes bytes) = 0;
    // Encode worker: a progressive frame and the `progress` describing it
    // (samples, standard error), which must reach the client first.
    virtual void deliverProgressiveFrame(std::uint32_t frameId, FrameBytes bytes,
                                         protocol::Progress progress) {
        (void)progress;
        deliverFrame(frameId, std::move(bytes));
    }
    // Any thread: a control message (a background task's progress or its
    // failure) for the client, sent in order on the session's strand.
    virtual void deliverMessage(protocol::ServerMessage message) { (void)message; }
    // The id a viewer names in join_session; constant for the sink's life.
    virtual std::string sessionId() const { return {}; }
    // Any thread: the session this sink was watching ended; close with `reason`.
    virtual void watchedSessionEnded(std::string reason) { (void)reason; }
};

}  // namespace obscura
