#include "obscura/net/HttpSession.h"

#include <chrono>
#include <filesystem>

#include <openssl/crypto.h>
#include <spdlog/spdlog.h>
#include <boost/asio/dispatch.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/net/HttpServer.h"
#include "obscura/net/OriginPolicy.h"
#include "obscura/protocol/DecodeError.h"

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

HttpSession::HttpSession(AnyStream&& stream, HttpServer& server,
                         std::unique_ptr<ConnectionLimiter::Ticket> ticket)
    : mStream(std::move(stream)), mServer(server), mTicket(std::move(ticket)) {}

void HttpSession::run() {
    net::dispatch(mStream.get_executor(), [self = shared_from_this()] {
        auto* tls = self->mStream.tls();
        if (tls == nullptr) return self->doRead();
        beast::get_lowest_layer(self->mStream)
            .expires_after(
                std::chrono::seconds(self->mServer.options().service.httpRequestTimeoutSeconds));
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
    mParser->header_limit(16 * 1024);
    mParser->body_limit(64 * 1024);  // GET only; upgrades carry no body
    // Headers and body together must arrive in time: a client trickling a
    // byte at a time (slowloris) is cut off.
    beast::get_lowest_layer(mStream).expires_after(
        std::chrono::seconds(mServer.options().service.httpRequestTimeoutSeconds));
    http::async_read(mStream, mBuffer, *mParser,
                     beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
}

template <typename Response>
void HttpSession::write(std::shared_ptr<Response> response) {
    mResponse = response;
    http::async_write(
        mStream, *response,
        beast::bind_front_handler(&HttpSession::onWrite, shared_from_this(), response->need_eof()));
}

bool HttpSession::metricsAuthorized(const Request& request) const {
    const std::string& token = mServer.options().authToken;
    if (!mServer.options().service.metricsRequireToken || token.empty()) return true;
    const auto header = request.find(http::field::authorization);
    if (header == request.end()) return false;
    const std::string expected = "Bearer " + token;
    const beast::string_view given = header->value();
    return given.size() == expected.size() &&
           CRYPTO_memcmp(given.data(), expected.data(), expected.size()) == 0;
}

void HttpSession::upgrade(Request request) {
    const auto origin = request.find(http::field::origin);
    std::optional<std::string_view> originValue;
    if (origin != request.end())
        originValue = std::string_view(origin->value().data(), origin->value().size());
    const beast::string_view hostHeader = request[http::field::host];
    const std::string_view host(hostHeader.data(), hostHeader.size());
    if (!originAllowed(originValue, host, mStream.tls() != nullptr,
                       mServer.options().service.allowedOrigins)) {
        ++mServer.metrics().originsRefused;
        spdlog::warn("refused a WebSocket upgrade from origin '{}'",
                     protocol::clipForEcho(*originValue, 100));
        auto res = std::make_shared<http::response<http::string_body>>(http::status::forbidden,
                                                                       request.version());
        res->set(http::field::server, "obscura-server");
        res->set(http::field::content_type, "text/plain");
        res->body() = "origin not allowed (allowed_origins)\n";
        res->keep_alive(false);
        res->prepare_payload();
        return write(res);
    }
    mServer.hooks().onWebSocket(std::move(mStream), std::move(request), std::move(mTicket));
}

bool HttpSession::serveFile(const Request& request, const std::string& file) {
    const std::string_view mime = mimeType(file);
    beast::error_code fileEc;
    http::file_body::value_type body;
    body.open(file.c_str(), beast::file_mode::scan, fileEc);
    if (fileEc) return false;
    if (request.method() == http::verb::head) {
        // HEAD: the GET's headers, Content-Length included, and no body.
        auto res =
            std::make_shared<http::response<http::empty_body>>(http::status::ok, request.version());
        res->set(http::field::server, "obscura-server");
        res->set(http::field::content_type, beast::string_view(mime.data(), mime.size()));
        res->content_length(body.size());
        res->keep_alive(request.keep_alive());
        write(res);
        return true;
    }
    auto res = std::make_shared<http::response<http::file_body>>(
        std::piecewise_construct, std::make_tuple(std::move(body)),
        std::make_tuple(http::status::ok, request.version()));
    res->set(http::field::server, "obscura-server");
    res->set(http::field::content_type, beast::string_view(mime.data(), mime.size()));
    res->keep_alive(request.keep_alive());
    res->prepare_payload();
    write(res);
    return true;
}

void HttpSession::onRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) {
        beast::get_lowest_layer(mStream).socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
        return;
    }
    if (ec) return;
    auto request = mParser->release();
    if (beast::websocket::is_upgrade(request)) return upgrade(std::move(request));
    const bool keepAlive = request.keep_alive();
    const bool head = request.method() == http::verb::head;
    auto send = [&](http::status status, std::string_view type, std::string body) {
        auto res = std::make_shared<http::response<http::string_body>>(status, request.version());
        res->set(http::field::server, "obscura-server");
        res->set(http::field::content_type, beast::string_view(type.data(), type.size()));
        res->set(http::field::cache_control, "no-store");
        res->keep_alive(keepAlive);
        res->body() = std::move(body);
        res->prepare_payload();
        // HEAD: same Content-Length as the GET would have, no body bytes.
        if (head) res->body().clear();
        write(res);
    };
    if (request.method() != http::verb::get && !head)
        return send(http::status::method_not_allowed, "text/plain", "GET only\n");
    const std::string target(request.target());
    const std::string path = target.substr(0, target.find('?'));
    if (path == "/health")
        return send(http::status::ok, "application/json", mServer.hooks().healthJson());
    if (path == "/metrics") {
        if (!metricsAuthorized(request))
            return send(http::status::unauthorized, "text/plain",
                        "/metrics needs Authorization: Bearer <token>\n");
        return send(http::status::ok, "text/plain; version=0.0.4", mServer.hooks().metricsText());
    }
    const std::string root = mServer.options().webRoot.string();
    if (auto file = resolveStaticPath(root, target); file && serveFile(request, *file)) return;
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
