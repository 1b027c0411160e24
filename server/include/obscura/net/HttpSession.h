#pragma once
// One HTTP(S) connection: answers GET requests and hands WebSocket upgrades
// to a WebSocketSession. With TLS the handshake comes first.
#include <memory>
#include <optional>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "obscura/net/AnyStream.h"

namespace obscura {

class Server;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
  public:
    HttpSession(AnyStream&& stream, Server& server);
    void run();

  private:
    void onHandshake(boost::beast::error_code ec);
    void doRead();
    void onRead(boost::beast::error_code ec, std::size_t bytes);
    void onWrite(bool close, boost::beast::error_code ec, std::size_t bytes);

    AnyStream mStream;
    boost::beast::flat_buffer mBuffer;
    Server& mServer;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> mParser;
    std::shared_ptr<void> mResponse;  // kept alive until the write completes
};

// The file under root that a request target names, or nullopt when it
// would leave root (.., absolute, NUL, backslash) or is not a plain file.
std::optional<std::string> resolveStaticPath(const std::string& root, std::string_view target);
std::string_view mimeType(std::string_view path);

}  // namespace obscura
