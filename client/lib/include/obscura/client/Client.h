#pragma once
// A blocking C++ client for the Obscura protocol (PROTOCOL.md): connects
// over WebSocket, performs the hello/welcome handshake, sends client
// messages and queues everything the server sends (decoded JSON messages
// and binary frames) for receive(). Network I/O runs on one internal
// thread; the public functions may be called from any one thread.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/DecodeError.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/protocol/ServerMessages.h"

namespace obscura::client {

struct ReceivedFrame {
    protocol::FrameHeader header;
    std::vector<std::uint8_t> payload;
    // When the network thread had the whole message: ackOf() tells the
    // server how long the frame was held here after that.
    std::chrono::steady_clock::time_point receivedAt{};
};

// The frame_ack for `frame`, sent now: its held_ms is the time since it
// arrived (decode, display and waiting in this client's queue), which the
// server leaves out of its link estimate (PROTOCOL.md "frame_ack").
protocol::FrameAck ackOf(const ReceivedFrame& frame);
// The same for a frame known by its id, view and arrival time.
protocol::FrameAck ackOf(std::uint32_t frameId, std::uint16_t viewId,
                         std::chrono::steady_clock::time_point receivedAt);

// A server message, a frame, or a message that failed to decode.
using Incoming = std::variant<protocol::ServerMessage, ReceivedFrame, protocol::DecodeError>;

struct RgbaImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;  // top row first
};

class Client {
  public:
    Client();
    ~Client();
    Client(const Client&) = delete;
    Client& operator=(const Client&) = delete;

    protocol::Expected<void, std::string> connect(const std::string& host, std::uint16_t port,
                                                  const std::string& target = "/");
    // Sends hello and waits for welcome (or the error refusing it).
    protocol::Expected<protocol::Welcome, protocol::ErrorMessage> handshake(
        protocol::Hello hello = {}, std::chrono::milliseconds timeout = std::chrono::seconds(10));

    // Sends a message; a zero seq is replaced by the next one. Returns the seq.
    std::uint32_t send(protocol::ClientMessage message);
    void sendText(std::string text);  // raw, for tests of malformed input
    void sendBinary(std::vector<std::uint8_t> bytes);
    std::uint32_t nextSeq() const { return mSeq + 1; }

    std::optional<Incoming> receive(std::chrono::milliseconds timeout);
    // Skips other input until a frame (or the message type) arrives.
    std::optional<ReceivedFrame> waitFrame(std::chrono::milliseconds timeout);
    std::optional<protocol::ServerMessage> waitMessage(std::string_view type,
                                                       std::chrono::milliseconds timeout);

    // Whether the server closed the connection, and its close code/reason.
    bool closed() const;
    int closeCode() const;
    std::string closeReason() const;
    void close();

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::uint32_t mSeq = 0;
};

// Decodes a JPEG payload to RGBA8 (libturbojpeg).
protocol::Expected<RgbaImage, std::string> decodeJpeg(std::span<const std::uint8_t> jpeg);

}  // namespace obscura::client
