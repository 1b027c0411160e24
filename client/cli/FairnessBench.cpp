#include "FairnessBench.h"

#include <chrono>
#include <exception>
#include <iomanip>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "Percentile.h"

namespace obscura::cli {

using Clock = std::chrono::steady_clock;

namespace {

// One line per neighbour; returns the frames/s of all together and sets
// `failed` when one ended early.
double reportNeighbours(const HeavyClients& heavy, const std::vector<std::uint64_t>& before,
                        const std::vector<std::uint64_t>& after, double seconds, bool& failed,
                        std::ostream& out) {
    double total = 0.0;
    for (std::size_t i = 0; i < before.size(); ++i) {
        const HeavyCounters& c = *heavy.counters()[i];
        const double frames = static_cast<double>(after[i] - before[i]);
        const double fps = seconds > 0.0 ? frames / seconds : 0.0;
        const double all = static_cast<double>(c.frames.load());
        const auto perFrame = [&](const std::atomic<std::uint64_t>& sum) {
            return all > 0.0 ? static_cast<double>(sum.load()) / all : 0.0;
        };
        total += fps;
        out << "  heavy " << i << ": frames " << after[i] - before[i] << " in " << seconds
            << " s  fps " << fps << "  MB/frame " << perFrame(c.bytes) / 1e6 << "  render ms/frame "
            << perFrame(c.renderUs) / 1e3 << "  encode ms/frame " << perFrame(c.encodeUs) / 1e3
            << "  errors " << c.errors.load();
        if (const std::string why = c.failure(); !why.empty()) {
            out << "  ENDED EARLY: " << why;
            failed = true;
        }
        out << "\n";
    }
    return total;
}

}  // namespace

bool runFairnessBench(client::Client& light, const Endpoint& endpoint, const BenchOptions& lo,
                      const FairnessOptions& o, std::ostream& out) {
    if (!openBenchSession(light, lo, out)) return false;
    const auto alone = measureLatency(light, lo, lo.warmup, 0);
    if (!alone) {
        out << "bench: the server closed the light client's connection\n";
        return false;
    }
    printLatency(*alone, lo, "light client alone", out);

    // The neighbours stop on their own after this even if never told to.
    const auto limit =
        std::chrono::seconds(o.startSeconds + 2 * (lo.maxSeconds + lo.frameTimeoutSeconds) + 60);
    std::optional<LatencySamples> loaded;
    double seconds = 0.0;
    double heavyFps = 0.0;
    bool failed = false;
    try {
        HeavyClients heavy(endpoint, o.heavy, o.neighbours, limit);
        const int started = heavy.waitLoaded(std::chrono::seconds(o.startSeconds));
        out << "neighbours: " << started << " of " << o.neighbours << " had frames within "
            << o.startSeconds << " s (" << o.heavy.dataset << ", " << o.heavy.method << ", "
            << o.heavy.size << "x" << o.heavy.size << " png, interactive_scale "
            << o.heavy.interactiveScale << ", still_quality " << o.heavy.stillQuality
            << ", camera every " << o.heavy.cameraMs << " ms)\n";
        const auto before = heavy.frames();
        const auto start = Clock::now();
        // One warm-up frame: the light session is warm from the first run.
        loaded = measureLatency(light, lo, 1, lo.warmup + lo.frames);
        seconds = std::chrono::duration<double>(Clock::now() - start).count();
        const auto after = heavy.frames();
        heavy.stop();
        heavyFps = reportNeighbours(heavy, before, after, seconds, failed, out);
    } catch (const std::exception& e) {
        out << "bench: neighbours: " << e.what() << "\n";
        return false;
    }
    if (!loaded) {
        out << "bench: the server closed the light client's connection\n";
        return false;
    }
    printLatency(*loaded, lo, "light client with " + std::to_string(o.neighbours) + " neighbours",
                 out);

    const double median = percentile(loaded->latency, 0.5);
    const double aloneMedian = percentile(alone->latency, 0.5);
    out << std::fixed << std::setprecision(2) << "fairness neighbours=" << o.neighbours
        << " light_median_ms=" << median << " light_p95_ms=" << percentile(loaded->latency, 0.95)
        << " light_max_ms=" << percentile(loaded->latency, 1.0)
        << " alone_median_ms=" << aloneMedian
        << " ratio=" << (aloneMedian > 0.0 ? median / aloneMedian : 0.0)
        << " heavy_fps=" << heavyFps << "\n";
    return !failed;
}

}  // namespace obscura::cli
