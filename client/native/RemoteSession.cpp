#include "RemoteSession.h"

#include <algorithm>
#include <cstdio>

#include "obscura/client/Client.h"

namespace obscura::native {
namespace {

namespace p = protocol;
using Clock = std::chrono::steady_clock;

constexpr std::size_t MAX_ERRORS = 8;
constexpr std::size_t MAX_TIMED_INPUTS = 256;
constexpr auto STATS_INTERVAL = std::chrono::seconds(2);

// Messages that change the rendered image; frames that reflect them count
// towards latency and "current".
bool isRenderInput(const p::ClientMessage& message) {
    return std::holds_alternative<p::SetCamera>(message) ||
           std::holds_alternative<p::SetLight>(message) ||
           std::holds_alternative<p::SetTransferFunction>(message) ||
           std::holds_alternative<p::SetMethod>(message) ||
           std::holds_alternative<p::SetViewport>(message) ||
           std::holds_alternative<p::SetQuality>(message) ||
           std::holds_alternative<p::OpenDataset>(message);
}

}  // namespace

RemoteSession::RemoteSession(std::string host, std::uint16_t port, std::function<void()> onUpdate)
    : mHost(std::move(host)), mPort(port), mOnUpdate(std::move(onUpdate)) {
    mView.status = "connecting to " + mHost + ":" + std::to_string(mPort);
    mThread = std::thread([this] { run(); });
}

RemoteSession::~RemoteSession() {
    mStop = true;
    if (mThread.joinable()) mThread.join();
}

void RemoteSession::send(p::ClientMessage message) {
    std::lock_guard lock(mMutex);
    if (isRenderInput(message)) ++mQueuedInputs;
    mOutgoing.push_back(std::move(message));
}

void RemoteSession::setCamera(p::SetCamera camera) {
    std::lock_guard lock(mMutex);
    ++mQueuedInputs;
    mPendingCamera = std::move(camera);
}

std::uint64_t RemoteSession::queuedInputs() const {
    std::lock_guard lock(mMutex);
    return mQueuedInputs;
}

std::optional<DisplayFrame> RemoteSession::takeFrame() {
    std::lock_guard lock(mMutex);
    std::optional<DisplayFrame> frame = std::move(mLatest);
    mLatest.reset();
    return frame;
}

void RemoteSession::frameShown(const DisplayFrame& frame) {
    std::lock_guard lock(mMutex);
    if (!mAckPending || frame.header.frameId > mAckPending->frameId)
        mAckPending = PendingAck{frame.header.frameId, frame.receivedAt};
}

SessionView RemoteSession::view() const {
    std::lock_guard lock(mMutex);
    SessionView view = mView;
    view.receiveFps = mReceiveRate.fps(Clock::now());
    view.receiveBitsPerSecond = mBitRate.bitsPerSecond(Clock::now());
    return view;
}

bool RemoteSession::offersPresets() const {
    std::lock_guard lock(mMutex);
    if (!mView.welcome) return false;
    const auto& features = mView.welcome->capabilities.features;
    return std::find(features.begin(), features.end(), "presets") != features.end();
}

void RemoteSession::recordError(std::string text) {
    std::fprintf(stderr, "obscura-client: %s\n", text.c_str());
    std::lock_guard lock(mMutex);
    mView.errors.push_back(std::move(text));
    if (mView.errors.size() > MAX_ERRORS) mView.errors.erase(mView.errors.begin());
}

bool RemoteSession::connectAndHandshake() {
    mClient = std::make_unique<client::Client>();
    auto connected = mClient->connect(mHost, mPort, "/ws");
    std::string failure;
    std::optional<p::Welcome> welcome;
    if (!connected) {
        failure =
            "cannot connect to " + mHost + ":" + std::to_string(mPort) + ": " + connected.error();
    } else {
        p::Hello hello;
        hello.client = "obscura-client (native)";
        hello.encodings = decodableEncodings();
        auto answer = mClient->handshake(hello);
        if (answer)
            welcome = *answer;
        else
            failure = "handshake refused: " + answer.error().message;
    }
    {
        std::lock_guard lock(mMutex);
        if (welcome) {
            mView.state = ConnectionState::Connected;
            mView.status = "connected to " + mHost + ":" + std::to_string(mPort) + " (" +
                           welcome->server + ", session " + welcome->sessionId + ")";
            mView.welcome = std::move(welcome);
        } else {
            mView.state = ConnectionState::Failed;
            mView.status = failure;
        }
    }
    if (!failure.empty()) recordError(failure);
    mOnUpdate();
    return failure.empty();
}

void RemoteSession::flushOutgoing() {
    std::deque<p::ClientMessage> outgoing;
    std::optional<p::SetCamera> camera;
    std::optional<PendingAck> ack;
    {
        std::lock_guard lock(mMutex);
        outgoing.swap(mOutgoing);
        camera = std::move(mPendingCamera);
        mPendingCamera.reset();
        ack = mAckPending;
        mAckPending.reset();
        mFlushedInputs = mQueuedInputs;
    }
    // The camera goes after the queued messages: it was set most recently.
    if (camera) outgoing.push_back(std::move(*camera));
    for (auto& message : outgoing) {
        const bool render = isRenderInput(message);
        const std::uint32_t seq = mClient->send(std::move(message));
        if (render) {
            mLastInputSeq = seq;
            mInputSentAt[seq] = Clock::now();
            if (mInputSentAt.size() > MAX_TIMED_INPUTS) mInputSentAt.erase(mInputSentAt.begin());
        }
    }
    if (ack) mClient->send(client::ackOf(ack->frameId, 0, ack->receivedAt));
}

void RemoteSession::handle(client::Incoming item) {
    if (auto* received = std::get_if<client::ReceivedFrame>(&item)) {
        // Decoding happens here, off the UI thread, in arrival order (h264).
        auto image = mDecoder.decode(received->header, received->payload);
        if (mDecoder.takeKeyframeRequest()) mClient->send(p::RequestKeyframe{});
        {
            std::lock_guard lock(mMutex);
            mView.keyframeRequests = mDecoder.keyframeRequests();
            mBitRate.frameReceived(Clock::now(), received->payload.size());
        }
        if (!image || !image->has_value()) {
            if (!image) recordError(image.error());
            // Still ack it, or a bad (or skipped) frame would stall flow control.
            mClient->send(client::ackOf(*received));
            return;
        }
        DisplayFrame frame;
        frame.header = received->header;
        frame.image = std::move(**image);
        frame.payloadBytes = received->payload.size();
        frame.decodeMs = mDecoder.lastDecodeMs();
        frame.codec = mDecoder.lastCodec();
        frame.receivedAt = received->receivedAt;
        // Latency: from the newest input this frame reflects, counted once.
        const std::uint32_t inputSeq = received->header.inputSeq;
        if (inputSeq > mLastTimedSeq) {
            auto it = mInputSentAt.upper_bound(inputSeq);
            if (it != mInputSentAt.begin()) {
                --it;
                if (it->first > mLastTimedSeq) {
                    frame.inputSentAt = it->second;
                    mLastTimedSeq = it->first;
                }
            }
        }
        std::lock_guard lock(mMutex);
        frame.queuedInputs = mQueuedInputs;
        frame.current =
            received->header.inputSeq >= mLastInputSeq && mFlushedInputs == mQueuedInputs;
        ++mView.framesReceived;
        mReceiveRate.frameReceived(Clock::now());
        mView.bytesReceived += frame.payloadBytes;
        if (mLatest) {
            ++mView.framesDropped;
            // The replaced frame's latency start carries over to its successor.
            if (!frame.inputSentAt) frame.inputSentAt = mLatest->inputSentAt;
        }
        mLatest = std::move(frame);
        return;
    }
    if (auto* error = std::get_if<p::DecodeError>(&item)) {
        recordError("undecodable server message: " + error->message);
        return;
    }
    auto& message = std::get<p::ServerMessage>(item);
    if (auto* error = std::get_if<p::ErrorMessage>(&message)) {
        recordError("server: " + std::string(p::toString(error->code)) +
                    (error->field.empty() ? "" : " (" + error->field + ")") + ": " +
                    error->message);
        return;
    }
    std::lock_guard lock(mMutex);
    if (auto* datasets = std::get_if<p::Datasets>(&message)) {
        mView.datasets = datasets->datasets;
    } else if (auto* opened = std::get_if<p::DatasetOpened>(&message)) {
        mView.dataset = opened->dataset;
        mView.datasetPreset = opened->preset;
        mView.patientToWorld = opened->patientToWorld;
        ++mView.datasetGeneration;
        mView.progress.reset();
    } else if (auto* presets = std::get_if<p::Presets>(&message)) {
        mView.presets = presets->presets;
    } else if (auto* stats = std::get_if<p::Stats>(&message)) {
        mView.serverStats = *stats;
    } else if (auto* progress = std::get_if<p::Progress>(&message)) {
        mView.progress = *progress;
    } else if (auto* bye = std::get_if<p::ServerBye>(&message)) {
        mView.state = ConnectionState::Closed;
        mView.status = "server closed the session: " + bye->reason;
    }
}

void RemoteSession::run() {
    if (!connectAndHandshake()) return;
    if (offersPresets()) mClient->send(p::ListPresets{});
    mClient->send(p::ListDatasets{});
    auto nextStats = Clock::now() + STATS_INTERVAL;
    while (!mStop) {
        flushOutgoing();
        if (Clock::now() >= nextStats) {
            mClient->send(p::GetStats{});
            nextStats = Clock::now() + STATS_INTERVAL;
        }
        // Short waits keep queued input flowing out promptly.
        if (auto item = mClient->receive(std::chrono::milliseconds(4))) {
            handle(std::move(*item));
            // Drain what else is queued before sending again.
            while (auto more = mClient->receive(std::chrono::milliseconds(0)))
                handle(std::move(*more));
            mOnUpdate();
        }
        if (mClient->closed()) {
            {
                std::lock_guard lock(mMutex);
                if (mView.state != ConnectionState::Closed) {
                    mView.state = ConnectionState::Closed;
                    mView.status = "connection closed" + (mClient->closeReason().empty()
                                                              ? std::string()
                                                              : ": " + mClient->closeReason());
                }
            }
            mOnUpdate();
            return;
        }
    }
    mClient->send(p::ClientBye{0, "window closed"});
    mClient->waitMessage("bye", std::chrono::milliseconds(500));
    mClient->close();
}

}  // namespace obscura::native
