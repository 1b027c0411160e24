#pragma once
// A connection's byte stream: plain TCP, or TLS over TCP when the server has
// a certificate. One type for both, so HttpSession and WebSocketSession are
// written once; the lowest layer is always the beast::tcp_stream (timeouts,
// endpoints).
#include <memory>
#include <optional>
#include <utility>

#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

namespace obscura {

class AnyStream {
  public:
    using TlsStream = boost::beast::ssl_stream<boost::beast::tcp_stream>;
    using executor_type = boost::beast::tcp_stream::executor_type;

    explicit AnyStream(boost::beast::tcp_stream&& tcp) : mTcp(std::move(tcp)) {}
    AnyStream(boost::beast::tcp_stream&& tcp, boost::asio::ssl::context& tls)
        : mTls(std::make_unique<TlsStream>(std::move(tcp), tls)) {}
    AnyStream(AnyStream&&) = default;
    AnyStream& operator=(AnyStream&&) = default;

    // Null for plain TCP.
    TlsStream* tls() { return mTls.get(); }
    boost::beast::tcp_stream& next_layer() { return mTls ? mTls->next_layer() : *mTcp; }
    executor_type get_executor() { return next_layer().get_executor(); }

    template <typename Buffers, typename Handler>
    auto async_read_some(const Buffers& buffers, Handler&& handler) {
        if (mTls) return mTls->async_read_some(buffers, std::forward<Handler>(handler));
        return mTcp->async_read_some(buffers, std::forward<Handler>(handler));
    }
    template <typename Buffers, typename Handler>
    auto async_write_some(const Buffers& buffers, Handler&& handler) {
        if (mTls) return mTls->async_write_some(buffers, std::forward<Handler>(handler));
        return mTcp->async_write_some(buffers, std::forward<Handler>(handler));
    }

    // WebSocket closing handshake hooks (found by argument-dependent lookup).
    friend void teardown(boost::beast::role_type role, AnyStream& stream,
                         boost::beast::error_code& ec) {
        using boost::beast::websocket::teardown;
        if (stream.mTls)
            teardown(role, *stream.mTls, ec);
        else
            teardown(role, *stream.mTcp, ec);
    }
    template <typename Handler>
    friend void async_teardown(boost::beast::role_type role, AnyStream& stream, Handler&& handler) {
        using boost::beast::websocket::async_teardown;
        if (stream.mTls)
            async_teardown(role, *stream.mTls, std::forward<Handler>(handler));
        else
            async_teardown(role, *stream.mTcp, std::forward<Handler>(handler));
    }

  private:
    std::optional<boost::beast::tcp_stream> mTcp;
    std::unique_ptr<TlsStream> mTls;
};

}  // namespace obscura
