#include "obscura/client/Client.h"

#include <turbojpeg.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/ServerCodec.h"

namespace obscura::client {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct Client::Impl {
    struct Out {
        std::string text;
        std::vector<std::uint8_t> binary;
        bool isBinary = false;
    };

    net::io_context io;
    websocket::stream<beast::tcp_stream> ws{io};
    beast::flat_buffer buffer;
    std::thread thread;
    std::deque<Out> out;  // io thread only

    mutable std::mutex mutex;
    std::condition_variable arrived;
    std::deque<Incoming> incoming;
    bool closed = false;
    int closeCode = 0;
    std::string closeReason;
    protocol::Limits limits;

    void doRead() {
        ws.async_read(buffer, [this](beast::error_code ec, std::size_t) {
            if (ec) {
                std::lock_guard lock(mutex);
                closed = true;
                closeCode = static_cast<int>(ws.reason().code);
                closeReason = std::string(ws.reason().reason.c_str());
                if (closeReason.empty() && ec != websocket::error::closed)
                    closeReason = ec.message();
                arrived.notify_all();
                return;
            }
            const auto data = buffer.data();
            const auto* bytes = static_cast<const std::uint8_t*>(data.data());
            std::optional<Incoming> item;
            if (ws.got_text()) {
                auto decoded = protocol::decodeServerMessage(
                    std::string_view(reinterpret_cast<const char*>(bytes), data.size()), limits);
                if (decoded)
                    item = std::move(decoded->message);
                else
                    item = decoded.error();
            } else {
                auto frame = protocol::decodeFrame({bytes, data.size()}, limits);
                if (frame)
                    item = ReceivedFrame{frame->header,
                                         {frame->payload.begin(), frame->payload.end()},
                                         std::chrono::steady_clock::now()};
                else
                    item = frame.error();
            }
            buffer.consume(buffer.size());
            {
                std::lock_guard lock(mutex);
                incoming.push_back(std::move(*item));
            }
            arrived.notify_all();
            doRead();
        });
    }

    void enqueue(Out o) {
        net::post(io, [this, o = std::move(o)]() mutable {
            out.push_back(std::move(o));
            if (out.size() == 1) doWrite();
        });
    }

    void doWrite() {
        Out& o = out.front();
        ws.binary(o.isBinary);
        auto done = [this](beast::error_code ec, std::size_t) {
            out.pop_front();
            if (!ec && !out.empty()) doWrite();
        };
        if (o.isBinary)
            ws.async_write(net::buffer(o.binary), done);
        else
            ws.async_write(net::buffer(o.text), done);
    }
};

Client::Client() : mImpl(std::make_unique<Impl>()) {}

Client::~Client() {
    close();
    if (mImpl->thread.joinable()) mImpl->thread.join();
}

protocol::Expected<void, std::string> Client::connect(const std::string& host, std::uint16_t port,
                                                      const std::string& target) {
    try {
        tcp::resolver resolver(mImpl->io);
        const auto results = resolver.resolve(host, std::to_string(port));
        beast::get_lowest_layer(mImpl->ws).connect(results);
        beast::get_lowest_layer(mImpl->ws).socket().set_option(tcp::no_delay(true));
        mImpl->ws.read_message_max(mImpl->limits.maxFramePayloadBytes() + 4096);
        mImpl->ws.handshake(host + ":" + std::to_string(port), target);
        // Bounds close(): a server that never answers the close frame must
        // not hang the thread that joins the I/O thread.
        websocket::stream_base::timeout timeout{};
        timeout.handshake_timeout = std::chrono::seconds(5);
        timeout.idle_timeout = websocket::stream_base::none();
        timeout.keep_alive_pings = false;
        mImpl->ws.set_option(timeout);
    } catch (const std::exception& e) {
        return std::string(e.what());
    }
    mImpl->doRead();
    mImpl->thread = std::thread([this] { mImpl->io.run(); });
    return {};
}

protocol::Expected<protocol::Welcome, protocol::ErrorMessage> Client::handshake(
    protocol::Hello hello, std::chrono::milliseconds timeout) {
    const std::uint32_t seq = send(hello);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        auto item = receive(std::max(left, std::chrono::milliseconds(0)));
        protocol::ErrorMessage failure;
        failure.seq = seq;
        if (!item) {
            failure.message = closed() ? "connection closed" : "no welcome in time";
            return failure;
        }
        if (auto* m = std::get_if<protocol::ServerMessage>(&*item)) {
            if (auto* welcome = std::get_if<protocol::Welcome>(m)) {
                mImpl->limits = welcome->capabilities.limits;
                return *welcome;
            }
            if (auto* error = std::get_if<protocol::ErrorMessage>(m)) return *error;
        }
    }
}

std::uint32_t Client::send(protocol::ClientMessage message) {
    std::uint32_t seq = protocol::seqOf(message);
    if (seq == 0) {
        seq = ++mSeq;
        std::visit([seq](auto& m) { m.seq = seq; }, message);
    } else {
        mSeq = std::max(mSeq, seq);
    }
    sendText(protocol::encodeClientMessage(message));
    return seq;
}

void Client::sendText(std::string text) {
    mImpl->enqueue({std::move(text), {}, false});
}

void Client::sendBinary(std::vector<std::uint8_t> bytes) {
    mImpl->enqueue({{}, std::move(bytes), true});
}

std::optional<Incoming> Client::receive(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mImpl->mutex);
    mImpl->arrived.wait_for(lock, timeout,
                            [&] { return !mImpl->incoming.empty() || mImpl->closed; });
    if (mImpl->incoming.empty()) return std::nullopt;
    Incoming item = std::move(mImpl->incoming.front());
    mImpl->incoming.pop_front();
    return item;
}

protocol::FrameAck ackOf(std::uint32_t frameId, std::uint16_t viewId,
                         std::chrono::steady_clock::time_point receivedAt) {
    protocol::FrameAck ack;
    ack.frameId = frameId;
    ack.viewId = viewId;
    if (receivedAt != std::chrono::steady_clock::time_point{}) {
        const double held =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - receivedAt)
                .count();
        ack.heldMs = std::clamp(held, 0.0, protocol::MAX_HELD_MS);
    }
    return ack;
}

protocol::FrameAck ackOf(const ReceivedFrame& frame) {
    return ackOf(frame.header.frameId, frame.header.viewId, frame.receivedAt);
}

std::optional<ReceivedFrame> Client::waitFrame(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) return std::nullopt;
        auto item = receive(left);
        if (!item) return std::nullopt;
        if (auto* frame = std::get_if<ReceivedFrame>(&*item)) return std::move(*frame);
    }
}

std::optional<protocol::ServerMessage> Client::waitMessage(std::string_view type,
                                                           std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) return std::nullopt;
        auto item = receive(left);
        if (!item) return std::nullopt;
        if (auto* m = std::get_if<protocol::ServerMessage>(&*item))
            if (protocol::typeOf(*m) == type) return std::move(*m);
    }
}

bool Client::closed() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->closed;
}

int Client::closeCode() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->closeCode;
}

std::string Client::closeReason() const {
    std::lock_guard lock(mImpl->mutex);
    return mImpl->closeReason;
}

void Client::close() {
    if (!mImpl->thread.joinable()) return;
    net::post(mImpl->io, [impl = mImpl.get()] {
        if (impl->ws.is_open())
            impl->ws.async_close(websocket::close_code::normal, [impl](beast::error_code) {
                // The read loop ends with the close; stop in case it already had.
                impl->io.stop();
            });
        else
            impl->io.stop();
    });
    mImpl->thread.join();
}

protocol::Expected<RgbaImage, std::string> decodeJpeg(std::span<const std::uint8_t> jpeg) {
    tjhandle handle = tjInitDecompress();
    if (handle == nullptr) return std::string("tjInitDecompress failed");
    int width = 0;
    int height = 0;
    int subsampling = 0;
    int colorspace = 0;
    if (tjDecompressHeader3(handle, jpeg.data(), static_cast<unsigned long>(jpeg.size()), &width,
                            &height, &subsampling, &colorspace) != 0) {
        std::string error = tjGetErrorStr2(handle);
        tjDestroy(handle);
        return error;
    }
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.rgba.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
    const int rc = tjDecompress2(handle, jpeg.data(), static_cast<unsigned long>(jpeg.size()),
                                 image.rgba.data(), width, 0, height, TJPF_RGBA, 0);
    std::string error = rc != 0 ? tjGetErrorStr2(handle) : "";
    tjDestroy(handle);
    if (rc != 0) return error;
    return image;
}

}  // namespace obscura::client
