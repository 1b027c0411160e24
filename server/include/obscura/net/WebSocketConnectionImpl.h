#pragma once
// The definitions of WebSocketConnection<Stream> (see WebSocketConnection.h).
// Included by WebSocketConnection.cpp for AnyStream and by tests for other
// streams.
#include <utility>

#include <spdlog/spdlog.h>

#include "obscura/net/WebSocketConnection.h"

namespace obscura {

template <typename Stream>
WebSocketConnection<Stream>::WebSocketConnection(Stream&& stream, ConnectionOptions options,
                                                 ServerMetrics& metrics,
                                                 std::unique_ptr<ConnectionLimiter::Ticket> ticket)
    : mWs(std::move(stream)),
      mOptions(options),
      mMetrics(metrics),
      mTicket(std::move(ticket)),
      mQueue(options.maxSendQueueBytes),
      mDeadline(mWs.get_executor()),
      mIdle(mWs.get_executor()),
      mCloseGrace(mWs.get_executor()),
      mPingTimer(mWs.get_executor()) {
    auto& lowest = boost::beast::get_lowest_layer(mWs);
    if constexpr (requires { lowest.socket(); }) {
        boost::beast::error_code ec;
        const auto endpoint = lowest.socket().remote_endpoint(ec);
        if (!ec) mPeer = endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
    }
}

template <typename Stream>
void WebSocketConnection<Stream>::start(std::shared_ptr<ConnectionHandler> handler,
                                        std::optional<Request> request) {
    namespace websocket = boost::beast::websocket;
    mHandler = std::move(handler);
    auto& lowest = boost::beast::get_lowest_layer(mWs);
    // The HTTP request's timeout ends here; the WebSocket's own timeouts
    // (handshake, idle pings) take over.
    if constexpr (requires { lowest.expires_never(); }) lowest.expires_never();
    mWs.set_option(websocket::stream_base::timeout::suggested(boost::beast::role_type::server));
    mWs.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(boost::beast::http::field::server, "obscura-server");
    }));
    mWs.read_message_max(mOptions.maxMessageBytes);
    auto done =
        boost::beast::bind_front_handler(&WebSocketConnection::onAccept, this->shared_from_this());
    if (request)
        mWs.async_accept(*request, std::move(done));
    else
        mWs.async_accept(std::move(done));
}

template <typename Stream>
void WebSocketConnection<Stream>::onAccept(boost::beast::error_code ec) {
    if (ec) return fail(ec, "accept");
    mHandler->onOpen();
    if (mClosing) return;
    doRead();
    if (mOptions.rttPingInterval.count() > 0) {
        mWs.control_callback(
            [weak = this->weak_from_this()](boost::beast::websocket::frame_type kind,
                                            boost::beast::string_view payload) {
                if (auto self = weak.lock()) self->onControl(kind, payload);
            });
        schedulePing();
    }
}

// The ping's payload, so the pong of a ping Beast sends on its own
// (keep-alive) is not taken for ours.
inline constexpr std::string_view RTT_PING_PAYLOAD = "obscura-rtt";

template <typename Stream>
void WebSocketConnection<Stream>::schedulePing() {
    mPingTimer.expires_after(mOptions.rttPingInterval);
    mPingTimer.async_wait([weak = this->weak_from_this()](boost::beast::error_code ec) {
        auto self = weak.lock();
        if (ec || !self || self->mClosing) return;
        self->sendPing();
    });
}

template <typename Stream>
void WebSocketConnection<Stream>::sendPing() {
    // Beast queues a ping behind a message being written, between its
    // fragments: what it measures is the path, plus the socket's backlog.
    mPingSentAt = std::chrono::steady_clock::now();
    const boost::beast::websocket::ping_data payload(RTT_PING_PAYLOAD.data(),
                                                     RTT_PING_PAYLOAD.size());
    mWs.async_ping(payload, [self = this->shared_from_this()](boost::beast::error_code ec) {
        if (ec) self->mPingSentAt.reset();
    });
}

template <typename Stream>
void WebSocketConnection<Stream>::onControl(boost::beast::websocket::frame_type kind,
                                            boost::beast::string_view payload) {
    if (kind != boost::beast::websocket::frame_type::pong || !mPingSentAt ||
        std::string_view(payload.data(), payload.size()) != RTT_PING_PAYLOAD)
        return;
    const auto rtt = std::chrono::steady_clock::now() - *mPingSentAt;
    mPingSentAt.reset();
    if (mClosing) return;
    mHandler->onRoundTrip(std::chrono::duration_cast<std::chrono::microseconds>(rtt));
    schedulePing();
}

template <typename Stream>
void WebSocketConnection<Stream>::doRead() {
    mWs.async_read(mBuffer, boost::beast::bind_front_handler(&WebSocketConnection::onRead,
                                                             this->shared_from_this()));
}

template <typename Stream>
void WebSocketConnection<Stream>::onRead(boost::beast::error_code ec, std::size_t) {
    namespace websocket = boost::beast::websocket;
    if (ec == websocket::error::closed) return markClosed();
    if (ec == websocket::error::message_too_big) return mHandler->onMessageTooBig();
    if (ec) return fail(ec, "read");
    if (mClosing) return;
    const std::string bytes = boost::beast::buffers_to_string(mBuffer.data());
    mBuffer.consume(mBuffer.size());
    if (mWs.got_text())
        mHandler->onText(bytes);
    else
        mHandler->onBinary({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
    if (!mClosing) doRead();
}

template <typename Stream>
void WebSocketConnection<Stream>::sendText(std::shared_ptr<const std::string> text) {
    enqueue({std::move(text), nullptr, 0});
}

template <typename Stream>
void WebSocketConnection<Stream>::sendFrame(FrameSlot slot, SharedBytes bytes) {
    enqueue({nullptr, std::move(bytes), slot});
}

template <typename Stream>
void WebSocketConnection<Stream>::enqueue(OutgoingQueue::Message message) {
    if (mClosing) {
        if (message.binary) releaseFrames({message.slot});
        return;
    }
    std::vector<FrameSlot> dropped;
    const auto pushed = mQueue.push(std::move(message), dropped);
    mMetrics.framesDropped += dropped.size();
    mMetrics.framesDroppedQueue += dropped.size();
    releaseFrames(dropped);
    if (pushed == OutgoingQueue::Push::OverCap)
        return close(CloseCode::policy_error,
                     "send queue over max_send_queue_bytes: the peer does not read");
    if (mQueue.size() == 1) doWrite();
}

template <typename Stream>
void WebSocketConnection<Stream>::dropWaitingFrames() {
    std::vector<FrameSlot> dropped;
    mQueue.dropWaitingFrames(dropped);
    mMetrics.framesDropped += dropped.size();
    mMetrics.framesDroppedQueue += dropped.size();
    releaseFrames(dropped);
}

template <typename Stream>
void WebSocketConnection<Stream>::releaseFrames(const std::vector<FrameSlot>& slots) {
    for (FrameSlot slot : slots) mHandler->onFrameDropped(slot);
}

template <typename Stream>
void WebSocketConnection<Stream>::doWrite() {
    const OutgoingQueue::Message& out = mQueue.front();
    mWs.binary(out.binary != nullptr);
    auto handler =
        boost::beast::bind_front_handler(&WebSocketConnection::onWrite, this->shared_from_this());
    if (out.binary)
        mWs.async_write(boost::asio::buffer(*out.binary), std::move(handler));
    else
        mWs.async_write(boost::asio::buffer(*out.text), std::move(handler));
}

template <typename Stream>
void WebSocketConnection<Stream>::onWrite(boost::beast::error_code ec, std::size_t bytes) {
    if (ec) return fail(ec, "write");
    mMetrics.bytesSent += bytes;
    if (mQueue.front().binary) ++mMetrics.framesSent;
    mQueue.pop();
    if (!mQueue.empty()) return doWrite();
    if (mClosing) startClose();
}

template <typename Stream>
void WebSocketConnection<Stream>::close(CloseCode code, std::string reason) {
    if (mClosing) return;
    mClosing = true;
    mDeadline.cancel();
    mIdle.cancel();
    mPingTimer.cancel();
    // A peer that reads nothing would hold the close (and its slot) forever.
    mCloseGrace.expires_after(mOptions.closeGrace);
    mCloseGrace.async_wait([weak = this->weak_from_this()](boost::beast::error_code ec) {
        if (ec) return;
        if (auto self = weak.lock()) self->closeSocket();
    });
    mCloseReason = boost::beast::websocket::close_reason(code);
    mCloseReason.reason = reason.substr(0, 120);
    if (code != CloseCode::normal && code != CloseCode::going_away) {
        spdlog::warn("session {} ({}): closing: {}", mLogName, mPeer, reason);
        // Frames not yet started are dropped: the peer broke the protocol.
        // Queued text (the error saying why) still goes out.
        dropWaitingFrames();
    }
    markClosed();
    if (mQueue.empty()) startClose();
}

template <typename Stream>
void WebSocketConnection<Stream>::startClose() {
    if (mCloseStarted) return;
    mCloseStarted = true;
    mWs.async_close(mCloseReason, [self = this->shared_from_this()](boost::beast::error_code) {
        self->mCloseGrace.cancel();
    });
}

template <typename Stream>
void WebSocketConnection<Stream>::markClosed() {
    if (mClosed) return;
    mClosed = true;
    mHandler->onClosed();
}

template <typename Stream>
void WebSocketConnection<Stream>::fail(boost::beast::error_code ec, const char* what) {
    if (ec == boost::asio::error::operation_aborted || ec == boost::beast::websocket::error::closed)
        return;
    spdlog::info("session {} ({}): {}: {}", mLogName, mPeer, what, ec.message());
    mClosing = true;
    mCloseStarted = true;  // no close handshake on a broken stream
    mDeadline.cancel();
    mIdle.cancel();
    mPingTimer.cancel();
    mCloseGrace.cancel();
    closeSocket();
    markClosed();
}

template <typename Stream>
void WebSocketConnection<Stream>::closeSocket() {
    boost::beast::get_lowest_layer(mWs).close();
}

template <typename Stream>
boost::asio::steady_timer& WebSocketConnection<Stream>::timer(Timer which) {
    return which == Timer::Deadline ? mDeadline : mIdle;
}

template <typename Stream>
void WebSocketConnection<Stream>::armTimer(Timer which, std::chrono::seconds after,
                                           std::function<void()> expired) {
    if (mClosing) return;
    auto& t = timer(which);
    t.expires_after(after);
    // A weak reference: a timer must not keep a finished connection alive.
    t.async_wait(
        [weak = this->weak_from_this(), expired = std::move(expired)](boost::beast::error_code ec) {
            if (ec) return;  // re-armed or cancelled
            auto self = weak.lock();
            if (self && !self->mClosing) expired();
        });
}

template <typename Stream>
void WebSocketConnection<Stream>::cancelTimer(Timer which) {
    timer(which).cancel();
}

}  // namespace obscura
