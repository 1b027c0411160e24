#pragma once
// obscura-cli --bench: set_camera -> frame latency on a live server
// (median, p95), frames/s, bytes/frame, and the server's overhead, i.e. the
// latency minus the render and encode times the frame header reports.
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/client/Client.h"

namespace obscura::cli {

struct BenchOptions {
    std::string dataset = "demo:phantom";
    std::string method = "phong";
    int size = 512;  // square viewport
    int jpegQuality = 80;
    int frames = 100;
    int warmup = 5;
    int maxSeconds = 60;           // a measurement ends this long after it began, frames or not
    int frameTimeoutSeconds = 60;  // how long one set_camera may wait for its frame
    // The stream bench (--encoding, StreamBench.h): a viewport other than
    // size x size (0: size), the orbit's step and distance.
    std::string encoding;
    int width = 0, height = 0;
    double degreesPerFrame = 1.0;
    double orbitDistance = 2.6 * 128.0;
    int viewportWidth() const { return width > 0 ? width : size; }
    int viewportHeight() const { return height > 0 ? height : size; }
};

// One measurement's samples, in milliseconds.
struct LatencySamples {
    std::vector<double> latency, render, encode, overhead;
    double bytes = 0.0;    // header and payload, all measured frames
    double seconds = 0.0;  // from the first measured set_camera to the last frame
    // Frames that did not come within the frame timeout; each is in
    // `latency` as the timeout itself, a lower bound.
    int timedOut = 0;
};

// open_dataset, method, viewport and quality of the measured (light)
// session; false, after printing why, when the dataset does not open.
bool openBenchSession(client::Client& client, const BenchOptions& options, std::ostream& out);

// `warmup` unmeasured, then up to options.frames measured camera changes,
// each sent when the previous one's frame came, for at most
// options.maxSeconds. Camera step numbers start at `firstStep`. nullopt when
// the connection closes.
std::optional<LatencySamples> measureLatency(client::Client& client, const BenchOptions& options,
                                             int warmup, int firstStep);

// The figures of a measurement, headed by `title`, and whether the targets
// (overhead < 2 ms, JPEG encode < 3 ms, medians) were met.
void printLatency(const LatencySamples& samples, const BenchOptions& options,
                  std::string_view title, std::ostream& out);

// Prints the figures; false when the server stops answering.
bool runLatencyBench(client::Client& client, const BenchOptions& options, std::ostream& out);

}  // namespace obscura::cli
