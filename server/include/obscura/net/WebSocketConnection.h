#pragma once
// One WebSocket connection over a byte stream (Beast "chat-multi" style): the
// handshake, a read loop handing whole messages to its ConnectionHandler, an
// outgoing queue with one write outstanding, the close handshake and the
// timers. Kept alive by its pending operations (shared_from_this); it owns
// its handler, so the session lives at least as long as the connection.
//
// A template on the stream: AnyStream (TCP or TLS) in the server, Beast's
// in-memory test::stream with fail_count in the tests. The definitions are in
// WebSocketConnectionImpl.h; WebSocketConnection.cpp instantiates AnyStream.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/net/AnyStream.h"
#include "obscura/net/Connection.h"
#include "obscura/net/ConnectionLimiter.h"
#include "obscura/net/OutgoingQueue.h"
#include "obscura/net/ServerMetrics.h"

namespace obscura {

struct ConnectionOptions {
    std::uint64_t maxMessageBytes = 0;    // a longer message: onMessageTooBig()
    std::uint64_t maxSendQueueBytes = 0;  // OutgoingQueue's cap
    std::chrono::seconds closeGrace{5};   // for a peer that does not read the close
    // Round-trip pings (RFC 6455 ping/pong, which every browser answers by
    // itself) this often; the handler gets each pong's round trip. 0: none.
    std::chrono::milliseconds rttPingInterval{0};
};

template <typename Stream>
class WebSocketConnection : public Connection,
                            public std::enable_shared_from_this<WebSocketConnection<Stream>> {
  public:
    using Request = boost::beast::http::request<boost::beast::http::string_body>;

    // `ticket`: the connection's place under the connection caps, held for
    // its life.
    WebSocketConnection(Stream&& stream, ConnectionOptions options, ServerMetrics& metrics,
                        std::unique_ptr<ConnectionLimiter::Ticket> ticket = nullptr);

    // Completes the upgrade of a request already read (or, without one,
    // reads it first) and hands every message to `handler` from then on.
    void start(std::shared_ptr<ConnectionHandler> handler, std::optional<Request> request);

    void sendText(std::shared_ptr<const std::string> text) override;
    void sendFrame(FrameSlot slot, SharedBytes bytes) override;
    void close(CloseCode code, std::string reason) override;
    bool closing() const override { return mClosing; }
    void armTimer(Timer timer, std::chrono::seconds after, std::function<void()> expired) override;
    void cancelTimer(Timer timer) override;
    boost::asio::any_io_executor executor() override { return mWs.get_executor(); }
    const std::string& peer() const override { return mPeer; }
    void setLogName(std::string name) override { mLogName = std::move(name); }

  private:
    void onAccept(boost::beast::error_code ec);
    void doRead();
    void onRead(boost::beast::error_code ec, std::size_t bytes);
    void enqueue(OutgoingQueue::Message message);
    void doWrite();
    void onWrite(boost::beast::error_code ec, std::size_t bytes);
    void dropWaitingFrames();
    void releaseFrames(const std::vector<FrameSlot>& slots);
    void startClose();
    void markClosed();
    // A failed read or write ends the connection: the socket is closed so
    // the other operation ends too, and the handler goes with it.
    void fail(boost::beast::error_code ec, const char* what);
    void closeSocket();
    boost::asio::steady_timer& timer(Timer which);
    // The round-trip pings: one outstanding at a time, its pong timed.
    void schedulePing();
    void sendPing();
    void onControl(boost::beast::websocket::frame_type kind, boost::beast::string_view payload);

    boost::beast::websocket::stream<Stream> mWs;
    ConnectionOptions mOptions;
    ServerMetrics& mMetrics;
    std::unique_ptr<ConnectionLimiter::Ticket> mTicket;
    std::shared_ptr<ConnectionHandler> mHandler;
    boost::beast::flat_buffer mBuffer;
    OutgoingQueue mQueue;
    boost::asio::steady_timer mDeadline;
    boost::asio::steady_timer mIdle;
    boost::asio::steady_timer mCloseGrace;
    boost::asio::steady_timer mPingTimer;
    std::optional<std::chrono::steady_clock::time_point> mPingSentAt;
    boost::beast::websocket::close_reason mCloseReason;
    bool mClosing = false;
    bool mClosed = false;  // onClosed() was called
    bool mCloseStarted = false;
    std::string mPeer;
    std::string mLogName;
};

extern template class WebSocketConnection<AnyStream>;

}  // namespace obscura
