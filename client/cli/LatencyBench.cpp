#include "LatencyBench.h"

#include "Percentile.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <ostream>
#include <vector>

namespace obscura::cli {

namespace p = protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

// The frame reflecting `seq`, acking it and anything older; nullopt on
// timeout or close.
std::optional<client::ReceivedFrame> frameFor(client::Client& c, std::uint32_t seq,
                                              std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (left <= 0ms) return std::nullopt;
        auto frame = c.waitFrame(left);
        if (!frame) return std::nullopt;
        c.send(client::ackOf(*frame));
        if (frame->header.inputSeq >= seq) return frame;
    }
}

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace

bool openBenchSession(client::Client& c, const BenchOptions& o, std::ostream& out) {
    c.send(p::OpenDataset{0, o.dataset});
    if (!c.waitMessage("dataset_opened", 120s)) {
        out << "bench: could not open " << o.dataset << "\n";
        return false;
    }
    p::SetMethod method;
    method.name = o.method;
    c.send(method);
    c.send(
        p::SetViewport{0, static_cast<std::uint32_t>(o.size), static_cast<std::uint32_t>(o.size)});
    p::SetQuality quality;
    quality.interactiveScale = 1.0;  // interactive frames at the full viewport
    quality.encoding = p::Encoding::Jpeg;
    quality.jpegQuality = static_cast<std::uint32_t>(o.jpegQuality);
    c.send(quality);
    return true;
}

std::optional<LatencySamples> measureLatency(client::Client& c, const BenchOptions& o, int warmup,
                                             int firstStep) {
    const std::chrono::milliseconds frameTimeout = std::chrono::seconds(o.frameTimeoutSeconds);
    LatencySamples s;
    const auto phaseStart = Clock::now();
    const auto phaseEnd = phaseStart + std::chrono::seconds(o.maxSeconds);
    Clock::time_point measuredStart = phaseStart;
    for (int i = 0; i < warmup + o.frames && Clock::now() < phaseEnd; ++i) {
        if (i == warmup) measuredStart = Clock::now();
        p::SetCamera camera;
        const double azimuth = std::fmod(3.0 * (firstStep + i), 360.0);
        camera.pose = p::Orbit{azimuth, 20.0, 2.6 * 128.0, {0.0, 0.0, 0.0}};
        const auto sent = Clock::now();
        const std::uint32_t seq = c.send(camera);
        auto frame = frameFor(c, seq, frameTimeout);
        if (!frame && c.closed()) return std::nullopt;
        if (i < warmup) continue;
        if (!frame) {
            // A starved client is a result, not a failure: the timeout is
            // a lower bound of its latency.
            ++s.timedOut;
            s.latency.push_back(msSince(sent));
            continue;
        }
        const double ms = msSince(sent);
        const double r = frame->header.renderUs / 1000.0;
        const double e = frame->header.encodeUs / 1000.0;
        s.latency.push_back(ms);
        s.render.push_back(r);
        s.encode.push_back(e);
        s.overhead.push_back(ms - r - e);
        s.bytes += static_cast<double>(frame->payload.size() + p::FRAME_HEADER_SIZE);
    }
    s.seconds = std::chrono::duration<double>(Clock::now() - measuredStart).count();
    return s;
}

void printLatency(const LatencySamples& s, const BenchOptions& o, std::string_view title,
                  std::ostream& out) {
    const double n = static_cast<double>(s.latency.size());
    const double received = static_cast<double>(s.render.size());
    out << std::fixed << std::setprecision(2);
    out << title << ": " << o.dataset << ", method " << o.method << ", " << o.size << "x" << o.size
        << " jpeg q" << o.jpegQuality << ", " << s.latency.size() << " frames\n";
    out << "  set_camera -> frame  median " << percentile(s.latency, 0.5) << " ms  p95 "
        << percentile(s.latency, 0.95) << " ms\n";
    if (s.timedOut > 0)
        out << "  " << s.timedOut << " frames not within " << o.frameTimeoutSeconds
            << " s, counted as their wait (a lower bound)\n";
    out << "  render (header)      median " << percentile(s.render, 0.5) << " ms\n";
    out << "  encode (header)      median " << percentile(s.encode, 0.5) << " ms  p95 "
        << percentile(s.encode, 0.95) << " ms\n";
    out << "  server overhead      median " << percentile(s.overhead, 0.5) << " ms  p95 "
        << percentile(s.overhead, 0.95) << " ms  (latency - render - encode)\n";
    out << "  frames/s " << (s.seconds > 0.0 ? n / s.seconds : 0.0) << "  bytes/frame "
        << std::setprecision(0) << (received > 0.0 ? s.bytes / received : 0.0) << "\n"
        << std::setprecision(2);
    const double medianOverhead = percentile(s.overhead, 0.5);
    const double medianEncode = percentile(s.encode, 0.5);
    out << "  target overhead < 2 ms median: " << (medianOverhead < 2.0 ? "met" : "missed") << "\n";
    out << "  target jpeg encode < 3 ms median: " << (medianEncode < 3.0 ? "met" : "missed")
        << "\n";
}

bool runLatencyBench(client::Client& c, const BenchOptions& o, std::ostream& out) {
    if (!openBenchSession(c, o, out)) return false;
    auto samples = measureLatency(c, o, o.warmup, 0);
    if (!samples) {
        out << "bench: the server closed the connection\n";
        return false;
    }
    printLatency(*samples, o, "latency bench", out);
    if (samples->timedOut > 0 || samples->latency.empty()) {
        out << "bench: frames missing\n";
        return false;
    }
    return true;
}

}  // namespace obscura::cli
