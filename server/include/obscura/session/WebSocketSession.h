#pragma once
// One WebSocket connection (Beast "chat-multi" style): every handler runs on
// the connection's strand, one write is outstanding at a time and outgoing
// messages wait in a queue of shared immutable buffers. Errors end in
// fail(); exceptions from message handling are caught here and never leave
// the session.
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <string>
#include <string_view>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/net/AnyStream.h"
#include "obscura/net/ConnectionLimiter.h"
#include "obscura/net/UploadReceiver.h"
#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/RateLimiter.h"
#include "obscura/protocol/SequenceChecker.h"
#include "obscura/protocol/ServerMessages.h"
#include "obscura/session/FrameSink.h"
#include "obscura/session/SessionContext.h"
#include "obscura/session/SliceViewSet.h"
#include "obscura/session/ViewState.h"

namespace obscura {

class WebSocketSession : public std::enable_shared_from_this<WebSocketSession>, public FrameSink {
  public:
    // `ticket`: the connection's place under the connection caps, held for
    // the session's life.
    WebSocketSession(AnyStream&& stream, SessionContext& context,
                     std::unique_ptr<ConnectionLimiter::Ticket> ticket = nullptr);
    ~WebSocketSession() override;

    // Completes the upgrade of an HTTP request already read.
    void run(boost::beast::http::request<boost::beast::http::string_body> request);
    // Thread-safe: sends bye {reason} and closes.
    void shutdown(std::string reason);

    void deliverFrame(std::uint32_t frameId, FrameBytes bytes) override;
    void deliverProgressiveFrame(std::uint32_t frameId, FrameBytes bytes,
                                 protocol::Progress progress) override;
    std::string sessionId() const override { return mSessionId; }
    void watchedSessionEnded(std::string reason) override;
    void deliverMessage(protocol::ServerMessage message) override;

  private:
    struct Outgoing {
        std::shared_ptr<const std::string> text;  // one of the two
        FrameBytes binary;
        std::uint32_t frameId = 0;  // binary: the window slot it holds
        std::uint16_t viewId = 0;   // binary: 0 the 3D view's window, else a slice view's
        std::size_t size() const { return text ? text->size() : binary->size(); }
    };

    void onAccept(boost::beast::error_code ec);
    void doRead();
    void onRead(boost::beast::error_code ec, std::size_t bytes);
    void handleText(std::string_view text);
    void handleMessage(const protocol::ClientMessage& message);
    // The handler table: one overload per client message type. A type
    // without its own overload is answered `unsupported`.
    template <typename M>
    void on(std::uint32_t seq, const M&) {
        sendError(seq, protocol::ErrorCode::Unsupported,
                  std::string(M::TYPE) + " is not supported by this server");
    }
    // Connection and session (SessionHandlers.cpp; auth, uploads, sharing
    // and pick in WebSocketSession.cpp, the PACS in PacsHandlers.cpp).
    void on(std::uint32_t seq, const protocol::Hello& m);
    void on(std::uint32_t seq, const protocol::Auth& m);
    void on(std::uint32_t seq, const protocol::ListDatasets& m);
    void on(std::uint32_t seq, const protocol::OpenDataset& m);  // WebSocketSession.cpp
    void on(std::uint32_t seq, const protocol::FrameAck& m);
    void on(std::uint32_t seq, const protocol::GetStats& m);
    void on(std::uint32_t seq, const protocol::CancelTask& m);
    void on(std::uint32_t seq, const protocol::ClientBye& m);
    void on(std::uint32_t seq, const protocol::UploadBegin& m);
    void on(std::uint32_t seq, const protocol::UploadChunk& m);
    void on(std::uint32_t seq, const protocol::UploadEnd& m);
    void on(std::uint32_t seq, const protocol::Pick& m);
    void on(std::uint32_t seq, const protocol::JoinSession& m);
    void on(std::uint32_t seq, const protocol::CreateShare& m);
    void on(std::uint32_t seq, const protocol::RevokeShare& m);
    void on(std::uint32_t seq, const protocol::SearchStudies& m);
    void on(std::uint32_t seq, const protocol::OpenSeries& m);
    // Transfer-function presets, the one source for every client
    // (PresetHandlers.cpp).
    void on(std::uint32_t seq, const protocol::ListPresets& m);
    // The view state (StateHandlers.cpp): each edit is checked, becomes the
    // session's state and goes to the render service.
    void on(std::uint32_t seq, const protocol::SetCamera& m);
    void on(std::uint32_t seq, const protocol::SetLight& m);
    void on(std::uint32_t seq, const protocol::SetTransferFunction& m);
    void on(std::uint32_t seq, const protocol::SetMethod& m);
    void on(std::uint32_t seq, const protocol::SetViewport& m);
    void on(std::uint32_t seq, const protocol::SetQuality& m);
    void on(std::uint32_t seq, const protocol::RequestStill& m);
    void on(std::uint32_t seq, const protocol::Screenshot& m);
    void on(std::uint32_t seq, const protocol::AddMesh& m);
    void on(std::uint32_t seq, const protocol::RemoveMesh& m);
    // request_still and screenshot: within max_still_pixels, one waiting at a time.
    void requestStill(std::uint32_t seq, bool screenshot);
    void sendMessage(const protocol::ServerMessage& message);
    void sendError(std::optional<std::uint32_t> seq, protocol::ErrorCode code, std::string message,
                   std::string field = {});
    void enqueue(Outgoing out);
    void doWrite();
    void onWrite(boost::beast::error_code ec, std::size_t bytes);
    void closeWith(boost::beast::websocket::close_code code, std::string reason);
    void fail(boost::beast::error_code ec, const char* what);
    // Connection-level policy: auth, idle timeout, close with a reason.
    void acceptInput(const protocol::ClientMessage& message);
    // Every input, valid or not, passes the rate limiter before it is even
    // decoded; false: refused (the first refusal of a run is answered, a
    // run longer than max_input_burst closes the connection).
    bool admitInputRate();
    // After hello (no token) or auth_ok: takes a session slot and registers
    // with the render service. False: the server is full (closed).
    bool admit();
    // Closes a connection that has not been admitted within auth_timeout_s,
    // and a closing connection whose peer does not read within a grace time.
    void armDeadline(std::chrono::seconds after, const char* why);
    void onBinary(std::span<const std::uint8_t> bytes);
    bool refuseUnauthorized(const protocol::ClientMessage& message);
    void listDatasets(std::uint32_t seq);
    void armIdleTimer();
    void startClose();
    // Runs `work` on the blocking pool; an exception there becomes an error
    // answering `seq`.
    template <typename Work>
    void runBlocking(std::uint32_t seq, Work work);
    // A dataset (and its labels, or null) becomes the session's: default
    // transfer function and camera, dataset_opened, a first frame.
    void showDataset(std::uint32_t seq, const LoadedDataset& loaded,
                     std::shared_ptr<const Volume> labels, std::uint64_t labelsId);
    void submitState(std::uint32_t seq);
    // frame_ack from the client: only ids that were sent (else bad_value).
    void clientAck(std::uint32_t seq, std::uint32_t frameId);
    // A frame that will never reach the client (dropped here, or closing)
    // gives back its window slot.
    void releaseFrame(std::uint32_t frameId, std::uint16_t viewId = 0);
    // Drops the frames queued behind the one being written, freeing their
    // window slots: they are stale once the queue is over its byte cap.
    void dropWaitingFrames();
    // A viewer may only send frame_ack, get_stats and bye.
    bool refuseIfViewer(const protocol::ClientMessage& message);
    // PACS (PacsHandlers.cpp).
    bool refuseWithoutPacs(std::uint32_t seq, const std::string& node);
    void finishSeries(const protocol::OpenSeries& m, std::uint32_t taskId,
                      std::optional<LoadedDataset> loaded,
                      const std::optional<pacs::PacsError>& pacsError, const std::string& loadError,
                      bool cancelled);
    bool cancelPacsTask(std::uint32_t taskId);

    boost::beast::websocket::stream<AnyStream> mWs;  // TCP or TLS
    boost::asio::steady_timer mIdleTimer;
    boost::asio::steady_timer mDeadline;  // auth timeout, then close grace
    boost::beast::flat_buffer mBuffer;
    SessionContext& mContext;
    std::unique_ptr<ConnectionLimiter::Ticket> mTicket;
    std::deque<Outgoing> mQueue;
    std::uint64_t mQueuedTextBytes = 0;
    std::uint64_t mQueuedFrameBytes = 0;
    std::uint32_t mHighestSentFrame = 0;  // strand: frame_ack may not name more
    std::uint32_t mRateRefusals = 0;      // consecutive inputs over the rate
    bool mClosing = false;
    bool mPending = false;     // counted in metrics.connectionsPending
    bool mRegistered = false;  // admitted: holds a slot and a render client
    bool mGreeted = false;
    std::uint64_t mClientId = 0;
    std::string mSessionId;
    std::string mPeer;
    protocol::SequenceChecker mSeq;
    protocol::RateLimiter mRate;
    ViewState mState;
    bool mHasDataset = false;
    std::uint32_t mLastSeq = 0;
    bool mAuthorized = false;  // no token configured, or auth_ok sent
    int mAuthFailures = 0;
    bool mCloseStarted = false;
    boost::beast::websocket::close_reason mCloseReason;
    std::unique_ptr<UploadReceiver> mUpload;
    std::uint64_t mUploadProgressStep = 0;  // last progress tenth sent
    std::uint64_t mUploadReserved = 0;      // quota bytes the upload in progress holds
    bool mViewer = false;                   // joined another session: only watches it

    // --- Slice views and measurements (issue 19; ViewHandlers.cpp,
    // MeasureHandlers.cpp, docs/mpr.md) ---
    void on(std::uint32_t seq, const protocol::SetView& m);
    void on(std::uint32_t seq, const protocol::RemoveView& m);
    void on(std::uint32_t seq, const protocol::Measure& m);
    SliceViewLimits sliceViewLimits() const;
    // set_view etc. need the "views" capability and a dataset; true: refused.
    bool refuseWithoutViews(std::uint32_t seq);
    // view_state of every slice view (`first` first), answering seq.
    void sendViewStates(std::uint32_t seq, const std::string& first);
    // A new dataset removes every slice view (view_removed for each).
    void dropSliceViews(std::uint32_t seq);
    void pickOnView(const protocol::Pick& m);
    void ackSliceFrame(std::uint32_t seq, std::uint32_t viewId, std::uint32_t frameId);
    // Starts the slice renders that are due on the blocking pool.
    void pumpSliceViews();
    void sliceFrameDone(const SliceJob& job, Result<FrameBytes> bytes);
    bool resolveMeasurePoints(const protocol::Measure& m, std::vector<glm::dvec3>& points);
    void measureRegion(std::uint32_t seq, const protocol::Measure& m, protocol::Measurement out);
    SliceViewSet mSliceViews;
    bool mViewsEnabled = false;  // hello asked for "views"
    std::uint32_t mSliceRendersRunning = 0;
    bool mMeasuring = false;  // a region measurement is on the pool
};

}  // namespace obscura
