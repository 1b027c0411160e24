#pragma once
// One client's protocol session over a Connection: what its messages mean.
// Every input passes the rate limit, the sequence check, the greeting and
// authentication, then the handler table sends it to the on() overload of
// its type. The session's state (dataset, view, upload, role) lives here;
// the bytes on the wire are the Connection's. Handlers run on the
// connection's strand; exceptions from them are caught here and never leave
// the session.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <boost/asio/any_io_executor.hpp>

#include "obscura/net/Connection.h"
#include "obscura/net/UploadReceiver.h"
#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/RateLimiter.h"
#include "obscura/protocol/SequenceChecker.h"
#include "obscura/protocol/ServerMessages.h"
#include "obscura/render/ScreenshotAnnotation.h"
#include "obscura/session/FrameSink.h"
#include "obscura/session/SessionContext.h"
#include "obscura/session/SliceViewSet.h"
#include "obscura/session/ViewState.h"

namespace obscura {

// The slot of a screenshot's annotated copy (AnnotationHandlers.cpp): it
// shares the screenshot's frame id and holds no flow-control window slot,
// so dropping it gives nothing back.
inline constexpr FrameSlot ANNOTATED_COPY_SLOT = FrameSlot{1} << 63;

class Session : public std::enable_shared_from_this<Session>,
                public ConnectionHandler,
                public FrameSink {
  public:
    // The connection owns the session (start() hands it over); the session
    // only watches the connection.
    Session(const std::shared_ptr<Connection>& connection, SessionContext& context);
    ~Session() override;

    // Thread-safe: sends bye {reason} and closes.
    void shutdown(std::string reason);

    // ConnectionHandler (the connection's strand).
    void onOpen() override;
    void onText(std::string_view text) override;
    void onBinary(std::span<const std::uint8_t> bytes) override;
    void onMessageTooBig() override;
    void onFrameDropped(FrameSlot slot) override;
    void onRoundTrip(std::chrono::microseconds rtt) override;
    void onClosed() override;

    // FrameSink (any thread; posts to the strand).
    void deliverFrame(std::uint32_t frameId, FrameBytes bytes) override;
    void deliverProgressiveFrame(std::uint32_t frameId, FrameBytes bytes,
                                 protocol::Progress progress) override;
    std::string sessionId() const override { return mSessionId; }
    void watchedSessionEnded(std::string reason) override;
    void deliverMessage(protocol::ServerMessage message) override;

  private:
    // --- The input path (Session.cpp) -------------------------------------
    // Every input, valid or not, passes the rate limiter before it is even
    // decoded; false: refused (the first refusal of a run is answered, a
    // run longer than max_input_burst closes the connection).
    bool admitInputRate();
    void handleText(std::string_view text);
    void handleBinary(std::span<const std::uint8_t> bytes);
    // The checks every decoded input goes through before its handler. Only
    // input that passes them counts as activity for the idle timeout.
    void acceptInput(const protocol::ClientMessage& message);
    void handleMessage(const protocol::ClientMessage& message);

    // --- Handlers: the table from message type to handler -----------------
    // One overload of on() per client message type; a type without its own
    // overload is answered `unsupported`. A feature adds its overloads as
    // one block below, defined in its own .cpp file.
    template <typename M>
    void on(std::uint32_t seq, const M&) {
        sendError(seq, protocol::ErrorCode::Unsupported,
                  std::string(M::TYPE) + " is not supported by this server");
    }
    // Connection-level messages (SessionHandlers.cpp).
    void on(std::uint32_t seq, const protocol::Hello& m);
    void on(std::uint32_t seq, const protocol::FrameAck& m);
    void on(std::uint32_t seq, const protocol::GetStats& m);
    void on(std::uint32_t seq, const protocol::CancelTask& m);
    void on(std::uint32_t seq, const protocol::ClientBye& m);
    // Authentication (SessionAdmission.cpp).
    void on(std::uint32_t seq, const protocol::Auth& m);
    // Datasets and meshes, loaded on the blocking pool (DatasetHandlers.cpp).
    void on(std::uint32_t seq, const protocol::ListDatasets& m);
    void on(std::uint32_t seq, const protocol::OpenDataset& m);
    void on(std::uint32_t seq, const protocol::AddMesh& m);
    // Uploads (UploadHandlers.cpp).
    void on(std::uint32_t seq, const protocol::UploadBegin& m);
    void on(std::uint32_t seq, const protocol::UploadChunk& m);
    void on(std::uint32_t seq, const protocol::UploadEnd& m);
    // Shared sessions (ShareHandlers.cpp).
    void on(std::uint32_t seq, const protocol::JoinSession& m);
    void on(std::uint32_t seq, const protocol::CreateShare& m);
    void on(std::uint32_t seq, const protocol::RevokeShare& m);
    // The view state (StateHandlers.cpp): each edit is checked, becomes the
    // session's state and goes to the render service; pick reads it.
    void on(std::uint32_t seq, const protocol::SetCamera& m);
    void on(std::uint32_t seq, const protocol::SetLight& m);
    void on(std::uint32_t seq, const protocol::SetTransferFunction& m);
    void on(std::uint32_t seq, const protocol::SetMethod& m);
    void on(std::uint32_t seq, const protocol::SetViewport& m);
    void on(std::uint32_t seq, const protocol::SetQuality& m);
    void on(std::uint32_t seq, const protocol::RequestStill& m);
    void on(std::uint32_t seq, const protocol::Screenshot& m);
    void on(std::uint32_t seq, const protocol::RemoveMesh& m);
    void on(std::uint32_t seq, const protocol::Pick& m);
    // The PACS (PacsHandlers.cpp).
    void on(std::uint32_t seq, const protocol::SearchStudies& m);
    void on(std::uint32_t seq, const protocol::OpenSeries& m);
    // Transfer-function presets, the one source for every client
    // (PresetHandlers.cpp).
    void on(std::uint32_t seq, const protocol::ListPresets& m);
    // Slice views and measurements (issue 19; ViewHandlers.cpp,
    // MeasureHandlers.cpp, docs/mpr.md).
    void on(std::uint32_t seq, const protocol::SetView& m);
    void on(std::uint32_t seq, const protocol::RemoveView& m);
    void on(std::uint32_t seq, const protocol::Measure& m);
    // Overlays of the 3D view: slice planes (issue 19; OverlayHandlers.cpp,
    // docs/mpr.md section 10).
    void on(std::uint32_t seq, const protocol::SetOverlays& m);
    // Video streaming (issue 20; VideoHandlers.cpp, PROTOCOL.md 5.1): the
    // encodings offered in welcome, the client's in hello, request_keyframe,
    // and set_quality's check that the client decodes what it asks for.
    void on(std::uint32_t seq, const protocol::RequestKeyframe& m);
    static std::vector<protocol::Encoding> serverEncodings();
    bool refuseEncoding(std::uint32_t seq, protocol::Encoding encoding);
    // --- End of the handler table -----------------------------------------

    // --- Sending and closing (Session.cpp) --------------------------------
    void sendMessage(const protocol::ServerMessage& message);
    void sendError(std::optional<std::uint32_t> seq, protocol::ErrorCode code, std::string message,
                   std::string field = {});
    // A normal or going-away close says bye {reason} first.
    void closeWith(Connection::CloseCode code, std::string reason);
    // The connection is gone or closing: nothing more goes out.
    bool closing() const;

    // --- Admission (SessionAdmission.cpp) ---------------------------------
    // After hello (no token) or auth_ok: takes a session slot and registers
    // with the render service. False: the server is full (closed).
    bool admit();
    bool refuseUnauthorized(const protocol::ClientMessage& message);
    // A viewer may only send frame_ack, get_stats and bye.
    bool refuseIfViewer(const protocol::ClientMessage& message);
    // Closes a connection that has not been admitted within auth_timeout_s.
    void armAdmissionDeadline();
    void armIdleTimer();

    // --- Frames, blocking work, the render service (SessionFrames.cpp) ----
    // Runs `work` on the blocking pool; an exception there becomes an error
    // answering `seq`.
    void runBlocking(std::uint32_t seq, std::function<void()> work);
    // A dataset (and its labels, or null) becomes the session's: default
    // transfer function and camera, dataset_opened, a first frame.
    void showDataset(std::uint32_t seq, const LoadedDataset& loaded,
                     std::shared_ptr<const Volume> labels, std::uint64_t labelsId);
    void submitState(std::uint32_t seq);
    // frame_ack from the client: only ids that were sent (else bad_value).
    void clientAck(std::uint32_t seq, const protocol::FrameAck& ack);
    // `viewId`: 0 the 3D view's window, else a slice view's.
    void sendFrame(std::uint32_t frameId, const FrameBytes& bytes, std::uint16_t viewId = 0);
    // A frame that will never reach the client gives back its window slot.
    void releaseFrame(std::uint32_t frameId, std::uint16_t viewId = 0);
    // request_still and screenshot: within max_still_pixels, one waiting at
    // a time. False: refused (the error is sent).
    bool requestStill(std::uint32_t seq, bool screenshot);

    // --- Uploads and the PACS (UploadHandlers.cpp, PacsHandlers.cpp) ------
    void abandonUpload();
    bool refuseWithoutPacs(std::uint32_t seq, const std::string& node);
    void finishSeries(const protocol::OpenSeries& m, std::uint32_t taskId,
                      std::optional<LoadedDataset> loaded,
                      const std::optional<pacs::PacsError>& pacsError, const std::string& loadError,
                      bool cancelled);
    bool cancelPacsTask(std::uint32_t taskId);

    std::weak_ptr<Connection> mConnection;
    boost::asio::any_io_executor mExecutor;  // the connection's strand
    SessionContext& mContext;
    std::string mSessionId;
    std::string mPeer;
    bool mClosing = false;
    bool mPending = false;     // counted in metrics.connectionsPending
    bool mRegistered = false;  // admitted: holds a slot and a render client
    bool mGreeted = false;
    bool mAuthorized = false;  // no token configured, or auth_ok sent
    int mAuthFailures = 0;
    bool mViewer = false;  // joined another session: only watches it
    std::uint64_t mClientId = 0;
    protocol::SequenceChecker mSeq;
    protocol::RateLimiter mRate;
    std::uint32_t mRateRefusals = 0;  // consecutive inputs over the rate
    std::uint32_t mLastSeq = 0;
    std::uint32_t mHighestSentFrame = 0;  // frame_ack may not name more
    ViewState mState;
    bool mHasDataset = false;
    std::unique_ptr<UploadReceiver> mUpload;
    std::uint64_t mUploadProgressStep = 0;  // last progress tenth sent
    std::uint64_t mUploadReserved = 0;      // quota bytes the upload in progress holds

    // --- Slice views and measurements (ViewHandlers.cpp, MeasureHandlers.cpp)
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
    bool mViewsEnabled = false;                        // hello asked for "views"
    std::vector<protocol::Encoding> mClientEncodings;  // hello.encodings (video)
    std::uint32_t mSliceRendersRunning = 0;
    bool mMeasuring = false;  // a region measurement is on the pool

    // --- Slice planes in the 3D view (OverlayHandlers.cpp) ----------------
    // Recomputes mState.planeOutlines from the slice views; a change goes
    // to the render service as a new state answering seq.
    void refreshPlaneOutlines(std::uint32_t seq);
    bool mSlicePlanes = false;  // set_overlays slice_planes

    // --- Annotated screenshots (AnnotationHandlers.cpp) -------------------
    // screenshot {annotate}: what to write on it, from the state it asked
    // for; the screenshot frame answering `seq`, once sent, gets an
    // annotated copy made on the blocking pool and sent after it.
    void armAnnotation(std::uint32_t seq);
    void annotateScreenshot(const FrameBytes& bytes);
    struct PendingAnnotation {
        std::uint32_t seq = 0;
        ScreenshotAnnotations annotations;
    };
    std::optional<PendingAnnotation> mPendingAnnotation;

    // --- Large datasets whose pyramid builds in the background (issue 17;
    // PyramidHandlers.cpp, docs/large-volumes.md) ---------------------------
    // open_dataset of a file whose pyramid must be built or verified: waits
    // for the catalog's job `taskId`, sending its progress, then shows it.
    struct PyramidWait;
    void waitForPyramid(std::uint32_t seq, const std::string& datasetId,
                        const std::string& labelsId, Result<std::uint32_t> taskId);
    void pollPyramid(std::uint32_t taskId);
    // The catalog's job tells it every step (posted to the strand).
    DatasetCatalog::PyramidProgress pyramidListener();
    void pyramidProgress(std::uint32_t taskId, double fraction, const std::string& stage);
    void pyramidReady(std::uint32_t seq, const std::string& datasetId, const std::string& labelsId,
                      std::uint32_t taskId);
    // cancel_task of the job this session waits for; false: not that task.
    bool cancelPyramidTask(std::uint32_t taskId);
    // The session stops waiting (a new open_dataset, its end).
    void leavePyramid();
    std::shared_ptr<PyramidWait> mPyramidWait;  // null: waits for no pyramid
    // Steps that arrived before waitForPyramid (the job starts at once).
    std::vector<std::pair<std::uint32_t, std::pair<double, std::string>>> mEarlyPyramidSteps;
};

}  // namespace obscura
