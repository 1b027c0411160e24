#include "obscura/net/HttpSession.h"

#include <chrono>
#include <filesystem>

#include <spdlog/spdlog.h>
#include <boost/asio/dispatch.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/net/Server.h"
#include "obscura/session/WebSocketSession.h"

namespace obscura {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

namespace {

constexpr const char* PLACEHOLDER_PAGE =
    "<!doctype html><html><head><meta charset=\"utf-8\"><title>Obscura</title></head>"
    "<body><h1>Obscura render server</h1><p>The web client is not built yet. The server "
    "speaks the Obscura protocol over WebSocket on this port; see "
    "<a href=\"/health\">/health</a> and <a href=\"/metrics\">/metrics</a>.</p></body></html>";

}  // namespace

std::optional<std::string> resolveStaticPath(const std::string& root, std::string_view target) {
    if (root.empty()) return std::nullopt;
    std::string_view path = target.substr(0, target.find_first_of("?#"));
    if (path.empty() || path.front() != '/') return std::nullopt;
    if (path.find('\0') != std::string_view::npos || path.find('\\') != std::string_view::npos ||
        path.find('%') != std::string_view::npos)
        return std::nullopt;  // no percent-decoding: encoded dots never reach the file system
    std::string relative(path.substr(1));
    if (relative.empty() || relative.back() == '/') relative += "index.html";
    // Every segment must be a plain name.
    std::size_t start = 0;
    while (start <= relative.size()) {
        const std::size_t end = std::min(relative.find('/', start), relative.size());
        const std::string_view segment(relative.data() + start, end - start);
        if (segment.empty() || segment == "." || segment == "..") return std::nullopt;
        start = end + 1;
    }
    std::error_code ec;
    const auto base = std::filesystem::weakly_canonical(root, ec);
    if (ec) return std::nullopt;
    const auto full = std::filesystem::weakly_canonical(base / relative, ec);
    if (ec) return std::nullopt;
    // Symlinks pointing out of the root are refused too.
    const auto rel = full.lexically_relative(base);
    if (rel.empty() || *rel.begin() == "..") return std::nullopt;
    if (!std::filesystem::is_regular_file(full, ec)) return std::nullopt;
    return full.string();
}

std::string_view mimeType(std::string_view path) {
    auto ends = [&](std::string_view ext) { return path.ends_with(ext); };
    if (ends(".html") || ends(".htm")) return "text/html; charset=utf-8";
    if (ends(".js") || ends(".mjs")) return "text/javascript";
    if (ends(".css")) return "text/css";
    if (ends(".json")) return "application/json";
    if (ends(".wasm")) return "application/wasm";
    if (ends(".png")) return "image/png";
    if (ends(".jpg") || ends(".jpeg")) return "image/jpeg";
    if (ends(".svg")) return "image/svg+xml";
    if (ends(".ico")) return "image/x-icon";
    return "application/octet-stream";
}

HttpSession::HttpSession(AnyStream&& stream, Server& server)
    : mStream(std::move(stream)), mServer(server) {}

void HttpSession::run() {
    net::dispatch(mStream.get_executor(), [self = shared_from_this()] {
        auto* tls = self->mStream.tls();
        if (tls == nullptr) return self->doRead();
        beast::get_lowest_layer(self->mStream).expires_after(std::chrono::seconds(30));
        tls->async_handshake(net::ssl::stream_base::server,
                             beast::bind_front_handler(&HttpSession::onHandshake, self));
    });
}

void HttpSession::onHandshake(beast::error_code ec) {
    // A plain-HTTP client on the TLS port, a bad certificate on the other
    // side: nothing to answer, the connection just ends.
    if (ec) return spdlog::debug("TLS handshake: {}", ec.message());
    doRead();
}

void HttpSession::doRead() {
    mParser.emplace();
    mParser->body_limit(64 * 1024);  // GET only; upgrades carry no body
    beast::get_lowest_layer(mStream).expires_after(std::chrono::seconds(30));
    http::async_read(mStream, mBuffer, *mParser,
                     beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
}

void HttpSession::onRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) {
        beast::get_lowest_layer(mStream).socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
        return;
    }
    if (ec) return;
    auto request = mParser->release();
    if (beast::websocket::is_upgrade(request)) {
        auto session =
            std::make_shared<WebSocketSession>(std::move(mStream), mServer.sessionContext());
        mServer.addSession(session);
        session->run(std::move(request));
        return;
    }
    const bool keepAlive = request.keep_alive();
    auto send = [&](http::status status, std::string_view type, std::string body) {
        auto res = std::make_shared<http::response<http::string_body>>(status, request.version());
        res->set(http::field::server, "obscura-server");
        res->set(http::field::content_type, beast::string_view(type.data(), type.size()));
        res->set(http::field::cache_control, "no-store");
        res->keep_alive(keepAlive);
        if (request.method() != http::verb::head) res->body() = std::move(body);
        res->prepare_payload();
        mResponse = res;
        http::async_write(
            mStream, *res,
            beast::bind_front_handler(&HttpSession::onWrite, shared_from_this(), res->need_eof()));
    };
    if (request.method() != http::verb::get && request.method() != http::verb::head)
        return send(http::status::method_not_allowed, "text/plain", "GET only\n");
    const std::string target(request.target());
    const std::string path = target.substr(0, target.find('?'));
    if (path == "/health") return send(http::status::ok, "application/json", mServer.healthJson());
    if (path == "/metrics")
        return send(http::status::ok, "text/plain; version=0.0.4", mServer.metricsText());
    const std::string root = mServer.webRoot().string();
    if (auto file = resolveStaticPath(root, target)) {
        beast::error_code fileEc;
        http::file_body::value_type body;
        body.open(file->c_str(), beast::file_mode::scan, fileEc);
        if (!fileEc) {
            auto res = std::make_shared<http::response<http::file_body>>(
                std::piecewise_construct, std::make_tuple(std::move(body)),
                std::make_tuple(http::status::ok, request.version()));
            res->set(http::field::server, "obscura-server");
            const std::string_view mime = mimeType(*file);
            res->set(http::field::content_type, beast::string_view(mime.data(), mime.size()));
            res->keep_alive(keepAlive);
            res->prepare_payload();
            mResponse = res;
            http::async_write(mStream, *res,
                              beast::bind_front_handler(&HttpSession::onWrite, shared_from_this(),
                                                        res->need_eof()));
            return;
        }
    }
    if (path == "/" || path == "/index.html")
        return send(http::status::ok, "text/html; charset=utf-8", PLACEHOLDER_PAGE);
    send(http::status::not_found, "text/plain", "not found\n");
}

void HttpSession::onWrite(bool close, beast::error_code ec, std::size_t) {
    mResponse.reset();
    if (ec) return;
    if (close) {
        beast::get_lowest_layer(mStream).socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
        return;
    }
    doRead();
}

}  // namespace obscura
