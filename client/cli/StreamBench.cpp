#include "StreamBench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <optional>
#include <string>
#include <vector>

#include "FrameImage.h"
#include "Percentile.h"
#include "Ssim.h"
#include "obscura/client/VideoDecoder.h"

namespace obscura::cli {

namespace p = protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

// Decodes every frame of one session in arrival order (h264 is a stream).
class FrameDecoder {
  public:
    protocol::Expected<client::RgbaImage, std::string> decode(const client::ReceivedFrame& f) {
        const auto& h = f.header;
        if (h.encoding != p::Encoding::H264) return native::decodeFrameImage(h, f.payload);
        return mVideo.decode(f.payload, (h.flags & p::FRAME_KEYFRAME) != 0,
                             static_cast<int>(h.width), static_cast<int>(h.height));
    }

  private:
    client::VideoDecoder mVideo;
};

// Viewport, method and quality before the dataset: opening it then draws
// exactly one interactive frame, in either session (the same jitter seed).
bool openSession(client::Client& c, const BenchOptions& o, p::Encoding encoding) {
    p::SetMethod method;
    method.name = o.method;
    c.send(method);
    c.send(p::SetViewport{0, static_cast<std::uint32_t>(o.viewportWidth()),
                          static_cast<std::uint32_t>(o.viewportHeight())});
    p::SetQuality quality;
    quality.interactiveScale = 1.0;
    quality.encoding = encoding;
    quality.jpegQuality = static_cast<std::uint32_t>(o.jpegQuality);
    // The bench measures the interactive stream: a still refined over
    // several frames between its steps would only add large frames to the
    // link estimate it prints, and time to each settle.
    quality.stillPasses = 1;
    c.send(quality);
    c.send(p::OpenDataset{0, o.dataset});
    return c.waitMessage("dataset_opened", 120s).has_value();
}

// Frames until one is final (the session is idle), each decoded by `decoder`
// and shown to `seen`.
template <typename Seen>
bool settle(client::Client& c, FrameDecoder* decoder, std::chrono::seconds timeout, Seen&& seen) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
        auto frame = c.waitFrame(
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
        if (!frame) return false;
        c.send(client::ackOf(*frame));
        if (decoder) (void)decoder->decode(*frame);
        seen(*frame);
        if (frame->header.flags & p::FRAME_FINAL) return true;
    }
    return false;
}

p::SetCamera cameraAt(const BenchOptions& o, int step) {
    p::SetCamera camera;
    camera.pose = p::Orbit{
        std::fmod(o.degreesPerFrame * step, 360.0), 20.0, o.orbitDistance, {0.0, 0.0, 0.0}};
    return camera;
}

// The frame reflecting `seq`; earlier ones are acked and shown to `seen`.
template <typename Seen>
std::optional<client::ReceivedFrame> frameFor(client::Client& c, std::uint32_t seq,
                                              std::chrono::seconds timeout, Seen&& seen) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
        auto frame = c.waitFrame(
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
        if (!frame) return std::nullopt;
        c.send(client::ackOf(*frame));
        if (frame->header.inputSeq >= seq) return frame;
        seen(*frame);
    }
    return std::nullopt;
}

// `image` at width x height by bilinear filtering: a frame the server's link
// adaptation sent smaller is compared as the client shows it, stretched.
std::vector<std::uint8_t> resized(const client::RgbaImage& image, int width, int height) {
    if (image.width == width && image.height == height) return image.rgba;
    std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * height * 4);
    const double sx = static_cast<double>(image.width) / width;
    const double sy = static_cast<double>(image.height) / height;
    const auto at = [&](int x, int y, int c) {
        x = std::clamp(x, 0, image.width - 1);
        y = std::clamp(y, 0, image.height - 1);
        return static_cast<double>(
            image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4 + c]);
    };
    for (int y = 0; y < height; ++y) {
        const double fy = (y + 0.5) * sy - 0.5;
        const int y0 = static_cast<int>(std::floor(fy));
        const double wy = fy - y0;
        for (int x = 0; x < width; ++x) {
            const double fx = (x + 0.5) * sx - 0.5;
            const int x0 = static_cast<int>(std::floor(fx));
            const double wx = fx - x0;
            for (int c = 0; c < 4; ++c) {
                const double top = at(x0, y0, c) * (1 - wx) + at(x0 + 1, y0, c) * wx;
                const double bottom = at(x0, y0 + 1, c) * (1 - wx) + at(x0 + 1, y0 + 1, c) * wx;
                out[(static_cast<std::size_t>(y) * width + x) * 4 + c] =
                    static_cast<std::uint8_t>(std::lround(top * (1 - wy) + bottom * wy));
            }
        }
    }
    return out;
}

double msBetween(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Measured {
    // For SSIM: the measured steps' frames, or for a stream (h264) every
    // frame from its start, since a delta frame decodes only after the rest.
    std::vector<client::ReceivedFrame> frames;
    std::vector<std::uint32_t> measuredIds;
    std::vector<double> latency, encode, decode;
    double bytes = 0.0;
    int scaled = 0;  // measured frames smaller than the viewport (link adaptation)
};

bool measure(client::Client& c, const BenchOptions& o, Measured& m, std::ostream& out) {
    FrameDecoder decoder;
    const auto timeout = std::chrono::seconds(o.frameTimeoutSeconds);
    const bool stream = o.encoding == "h264";
    const auto keep = [&](const client::ReceivedFrame& f) {
        if (stream && f.header.encoding == p::Encoding::H264) m.frames.push_back(f);
    };
    if (!settle(c, &decoder, timeout, keep)) return false;
    for (int i = 0; i < o.warmup + o.frames; ++i) {
        const auto sent = Clock::now();
        const std::uint32_t seq = c.send(cameraAt(o, i));
        auto frame = frameFor(c, seq, timeout, [&](const client::ReceivedFrame& f) {
            (void)decoder.decode(f);  // keeps a stream's decoder in step
            keep(f);
        });
        const auto received = Clock::now();
        if (!frame) {
            out << "stream bench: no frame for step " << i << "\n";
            return false;
        }
        auto image = decoder.decode(*frame);
        const auto decoded = Clock::now();
        if (!image) {
            out << "stream bench: step " << i << " does not decode: " << image.error() << "\n";
            return false;
        }
        if (stream || i >= o.warmup) m.frames.push_back(*frame);
        if (i < o.warmup) continue;
        m.measuredIds.push_back(frame->header.frameId);
        m.latency.push_back(msBetween(sent, received));
        m.decode.push_back(msBetween(received, decoded));
        m.encode.push_back(frame->header.encodeUs / 1000.0);
        m.bytes += static_cast<double>(frame->payload.size() + frame->header.headerSize);
    }
    return true;
}

// The same states raw in `ref`; mean SSIM of each decoded frame against its twin.
std::optional<double> compare(client::Client& ref, const BenchOptions& o, Measured& m,
                              std::ostream& out) {
    const auto timeout = std::chrono::seconds(o.frameTimeoutSeconds);
    if (!settle(ref, nullptr, timeout, [](const auto&) {})) return std::nullopt;
    FrameDecoder decoder;  // the kept frames again, in order, from the stream's start
    double sum = 0.0;
    std::size_t next = 0, compared = 0;
    for (int i = 0; i < o.warmup + o.frames; ++i) {
        auto raw = frameFor(ref, ref.send(cameraAt(o, i)), timeout, [](const auto&) {});
        if (!raw || raw->header.encoding != p::Encoding::Raw) {
            out << "stream bench: no raw reference for step " << i << "\n";
            return std::nullopt;
        }
        if (i < o.warmup) continue;
        // Up to the measured frame of this step (a stream's earlier frames decode first).
        if (next >= m.frames.size() || compared >= m.measuredIds.size()) return std::nullopt;
        const std::uint32_t id = m.measuredIds[compared++];
        auto image = decoder.decode(m.frames[next]);
        while (m.frames[next].header.frameId != id && next + 1 < m.frames.size())
            image = decoder.decode(m.frames[++next]);
        ++next;
        if (!image) {
            out << "stream bench: step " << i << ": " << image.error() << "\n";
            return std::nullopt;
        }
        const int w = static_cast<int>(raw->header.width);
        const int h = static_cast<int>(raw->header.height);
        if (image->width != w || image->height != h) ++m.scaled;
        sum += ssimRgba(resized(*image, w, h), raw->payload, w, h);
    }
    return sum / static_cast<double>(std::max<std::size_t>(1, compared));
}

// The server's estimate of this session's link and its choice (stats.session.link).
void printLink(client::Client& c, std::ostream& out) {
    const std::uint32_t seq = c.send(p::GetStats{});
    const auto reply = c.waitMessage("stats", 10s);
    const auto* stats = reply ? std::get_if<p::Stats>(&*reply) : nullptr;
    if (!stats || stats->seq != seq || !stats->session || !stats->session->link) {
        out << "stream bench: no link estimate in stats\n";
        return;
    }
    const p::LinkStats& l = *stats->session->link;
    out << std::fixed << std::setprecision(1) << "link rtt_min_ms=" << l.rttMinMs
        << " rtt_ms=" << l.rttMs << " delivery_kbps=" << l.deliveryKbps
        << " latency_estimate_ms=" << l.latencyEstimateMs << " level=" << l.level
        << " scale_factor=" << std::setprecision(2) << l.scaleFactor
        << " jpeg_quality=" << l.jpegQuality << " video_kbps=" << l.videoKbps
        << " changes=" << l.changes << std::setprecision(1) << " client_held_ms=" << l.clientHeldMs
        << "\n";
}

}  // namespace

bool runStreamBench(client::Client& c, const Endpoint& endpoint, const BenchOptions& o,
                    std::ostream& out) {
    const auto encoding = p::enumFromString<p::Encoding>(o.encoding);
    if (!encoding) {
        out << "stream bench: unknown encoding " << o.encoding << "\n";
        return false;
    }
    client::Client ref;
    if (!ref.connect(endpoint.host, endpoint.port, endpoint.path) || !ref.handshake()) {
        out << "stream bench: the reference session does not connect\n";
        return false;
    }
    if (!openSession(c, o, *encoding) || !openSession(ref, o, p::Encoding::Raw)) {
        out << "stream bench: could not open " << o.dataset << "\n";
        return false;
    }
    Measured m;
    if (!measure(c, o, m, out)) return false;
    // The measured session's idle still must be done: while it renders, the
    // scheduler would count the reference as a second busy session and may
    // lower its interactive scale (FrameScheduler's admission).
    const auto ignore = [](const client::ReceivedFrame&) {};
    if (!settle(c, nullptr, std::chrono::seconds(o.frameTimeoutSeconds), ignore)) return false;
    printLink(c, out);
    const auto ssim = compare(ref, o, m, out);
    ref.close();
    if (!ssim) return false;
    if (m.scaled > 0)
        out << "stream bench: " << m.scaled << " frames were sent smaller (link adaptation)\n";
    const double n = static_cast<double>(m.latency.size());
    out << std::fixed << std::setprecision(2) << "stream bench: " << o.dataset << ", method "
        << o.method << ", " << o.viewportWidth() << "x" << o.viewportHeight() << ", "
        << o.degreesPerFrame << " degrees per frame, " << m.latency.size() << " frames\n";
    out << "stream encoding=" << o.encoding << std::setprecision(0)
        << " bytes_per_frame=" << (n > 0 ? m.bytes / n : 0.0) << std::setprecision(2)
        << " encode_ms=" << percentile(m.encode, 0.5) << " decode_ms=" << percentile(m.decode, 0.5)
        << " latency_median_ms=" << percentile(m.latency, 0.5)
        << " latency_p95_ms=" << percentile(m.latency, 0.95) << std::setprecision(4)
        << " ssim=" << *ssim << "\n";
    return true;
}

}  // namespace obscura::cli
