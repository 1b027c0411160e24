#pragma once
// The two sides of a WebSocket connection's contract with what it carries.
// A Connection moves text and binary messages and knows nothing of their
// meaning; its ConnectionHandler (the protocol session) gives them meaning.
// Both run on the connection's strand: every call below happens there.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <boost/asio/any_io_executor.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "obscura/net/OutgoingQueue.h"

namespace obscura {

class Connection {
  public:
    // Timers the handler may arm: one deadline (e.g. "admitted within
    // auth_timeout_s") and one idle timeout. Both end when closing starts.
    enum class Timer { Deadline, Idle };
    using CloseCode = boost::beast::websocket::close_code;

    virtual ~Connection() = default;

    // Queued behind what is being written. A text over the send-queue cap
    // closes the connection (the peer does not read); a frame may be dropped
    // as stale instead, which the handler learns from onFrameDropped().
    virtual void sendText(std::shared_ptr<const std::string> text) = 0;
    // `slot`: the flow-control window slot the frame holds.
    virtual void sendFrame(FrameSlot slot, SharedBytes bytes) = 0;
    // Starts the close handshake with `reason` (clipped to 120 bytes). A
    // normal or going-away close first sends what is queued; any other code
    // (the peer broke the rules) drops the frames not yet started. Nothing
    // more is read. A peer that reads nothing is cut off after a grace time.
    virtual void close(CloseCode code, std::string reason) = 0;
    virtual bool closing() const = 0;
    // Re-arming replaces the previous wait; `expired` runs on the strand.
    virtual void armTimer(Timer timer, std::chrono::seconds after,
                          std::function<void()> expired) = 0;
    virtual void cancelTimer(Timer timer) = 0;

    virtual boost::asio::any_io_executor executor() = 0;
    // "address:port" of the peer ("" when unknown).
    virtual const std::string& peer() const = 0;
    // The name its log lines carry (the session id).
    virtual void setLogName(std::string name) = 0;
};

class ConnectionHandler {
  public:
    virtual ~ConnectionHandler() = default;
    // The WebSocket handshake finished; reading starts unless the handler
    // closes.
    virtual void onOpen() = 0;
    virtual void onText(std::string_view text) = 0;
    virtual void onBinary(std::span<const std::uint8_t> bytes) = 0;
    // A message over the read limit arrived; the handler says why and closes.
    virtual void onMessageTooBig() = 0;
    // A frame given to sendFrame() will never reach the peer (dropped as
    // stale, or the connection closing): its window slot reopens.
    virtual void onFrameDropped(FrameSlot slot) = 0;
    // The connection's round-trip ping came back after `rtt` (only when
    // ConnectionOptions::rttPingInterval is set).
    virtual void onRoundTrip(std::chrono::microseconds rtt) { (void)rtt; }
    // Once: the connection closes (either side asked, the send queue
    // overflowed, or the stream failed). Nothing more is read; only queued
    // output may still go out.
    virtual void onClosed() = 0;
};

}  // namespace obscura
