#pragma once
// The window's connection to the server, on its own thread: connects,
// handshakes, sends what the UI queues, receives and decodes frames, and
// publishes the latest decoded frame and the session state. The UI thread
// only ever takes a mutex for a copy or a queue push, so it never waits on
// the socket (PROTOCOL.md flow control: the UI acks a frame once shown).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "BitRate.h"
#include "FrameImage.h"
#include "FrameRate.h"
#include "StreamDecoder.h"
#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/ServerMessages.h"

namespace obscura::native {

struct DisplayFrame {
    protocol::FrameHeader header;
    RgbaImage image;
    std::size_t payloadBytes = 0;
    double decodeMs = 0.0;  // on the network thread (StreamDecoder)
    std::string codec;      // what decoded it: "h264 (libavcodec)", "jpeg", ...
    std::chrono::steady_clock::time_point receivedAt{};  // off the network (frame_ack held_ms)
    // When the input this frame first reflects was sent; empty when the
    // frame reflects no new input (a refinement, a re-send).
    std::optional<std::chrono::steady_clock::time_point> inputSentAt;
    // Whether the frame reflects every rendering input queued before it
    // arrived; compare queuedInputs with RemoteSession::queuedInputs() to
    // know whether newer input has been queued since.
    bool current = false;
    std::uint64_t queuedInputs = 0;
};

enum class ConnectionState { Connecting, Connected, Failed, Closed };

// What the UI shows about the session; copied out under the lock.
struct SessionView {
    ConnectionState state = ConnectionState::Connecting;
    std::string status;  // human-readable: "connected to ...", the failure
    std::optional<protocol::Welcome> welcome;
    std::vector<protocol::DatasetInfo> datasets;
    std::optional<protocol::DatasetInfo> dataset;  // the open one
    std::uint32_t datasetGeneration = 0;           // +1 per dataset_opened
    std::string datasetPreset;                     // the preset the server applied to it
    // Patient (LPS) -> the 3D view's world frame, row-major (orientation cube).
    std::optional<std::array<double, 9>> patientToWorld;
    std::vector<protocol::TfPreset> presets;  // the server's (list_presets)
    std::optional<protocol::Stats> serverStats;
    std::optional<protocol::Progress> progress;
    std::vector<std::string> errors;  // newest last, at most 8
    std::uint64_t framesReceived = 0;
    std::uint64_t framesDropped = 0;  // decoded but replaced before shown
    std::uint64_t bytesReceived = 0;
    double receiveFps = 0.0;             // frames received per second (FrameRate.h)
    double receiveBitsPerSecond = 0.0;   // of frame payloads (BitRate.h)
    std::uint64_t keyframeRequests = 0;  // request_keyframe sent (a broken h264 stream)
};

class RemoteSession {
  public:
    // onUpdate runs on the network thread whenever something new arrived
    // (used to wake the UI's event loop); it must not block.
    RemoteSession(std::string host, std::uint16_t port, std::function<void()> onUpdate);
    ~RemoteSession();
    RemoteSession(const RemoteSession&) = delete;
    RemoteSession& operator=(const RemoteSession&) = delete;

    // Queues a message, sent in order. Rendering inputs are timed for the
    // latency statistic.
    void send(protocol::ClientMessage message);
    // Latest wins: camera moves faster than frames arrive are coalesced.
    void setCamera(protocol::SetCamera camera);
    // The newest decoded frame not yet taken, if any.
    std::optional<DisplayFrame> takeFrame();
    // Flow control: the UI has shown this frame.
    void frameShown(const DisplayFrame& frame);
    SessionView view() const;
    // Rendering inputs queued so far (send() and setCamera()).
    std::uint64_t queuedInputs() const;

  private:
    void run();
    bool connectAndHandshake();
    void flushOutgoing();
    void handle(client::Incoming item);
    void recordError(std::string text);
    // Whether the server answers list_presets (welcome feature "presets").
    bool offersPresets() const;

    const std::string mHost;
    const std::uint16_t mPort;
    const std::function<void()> mOnUpdate;
    std::atomic<bool> mStop{false};

    mutable std::mutex mMutex;
    std::deque<protocol::ClientMessage> mOutgoing;
    std::optional<protocol::SetCamera> mPendingCamera;
    struct PendingAck {
        std::uint32_t frameId = 0;
        std::chrono::steady_clock::time_point receivedAt{};
    };
    std::optional<PendingAck> mAckPending;  // the newest frame shown, not yet acked
    std::optional<DisplayFrame> mLatest;
    SessionView mView;
    std::uint64_t mQueuedInputs = 0;
    std::uint64_t mFlushedInputs = 0;  // of mQueuedInputs, those already sent
    FrameRate mReceiveRate;
    BitRate mBitRate;

    // Network thread only.
    std::unique_ptr<client::Client> mClient;
    StreamDecoder mDecoder;
    std::map<std::uint32_t, std::chrono::steady_clock::time_point> mInputSentAt;
    std::uint32_t mLastInputSeq = 0;
    std::uint32_t mLastTimedSeq = 0;
    std::thread mThread;
};

}  // namespace obscura::native
