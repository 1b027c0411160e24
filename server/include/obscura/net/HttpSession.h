#pragma once
// One HTTP(S) connection: answers GET requests and hands WebSocket upgrades
// to the server's onWebSocket hook. With TLS the handshake comes first.
#include <memory>
#include <optional>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "obscura/net/AnyStream.h"
#include "obscura/net/ConnectionLimiter.h"

namespace obscura {

class HttpServer;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
  public:
    // `ticket`: this connection's place under the connection caps; it moves
    // on with the stream on an upgrade.
    HttpSession(AnyStream&& stream, HttpServer& server,
                std::unique_ptr<ConnectionLimiter::Ticket> ticket);
    void run();

  private:
    using Request = boost::beast::http::request<boost::beast::http::string_body>;
    void onHandshake(boost::beast::error_code ec);
    void doRead();
    void onRead(boost::beast::error_code ec, std::size_t bytes);
    void onWrite(bool close, boost::beast::error_code ec, std::size_t bytes);
    void upgrade(Request request);
    // False when the file cannot be opened (nothing was sent).
    bool serveFile(const Request& request, const std::string& file);
    bool metricsAuthorized(const Request& request) const;
    template <typename Response>
    void write(std::shared_ptr<Response> response);

    AnyStream mStream;
    boost::beast::flat_buffer mBuffer;
    HttpServer& mServer;
    std::unique_ptr<ConnectionLimiter::Ticket> mTicket;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> mParser;
    std::shared_ptr<void> mResponse;  // kept alive until the write completes
};

// The file under root that a request target names, or nullopt when it
// would leave root (.., absolute, NUL, backslash) or is not a plain file.
std::optional<std::string> resolveStaticPath(const std::string& root, std::string_view target);
std::string_view mimeType(std::string_view path);

}  // namespace obscura
