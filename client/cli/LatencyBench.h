#pragma once
// obscura-cli --bench: set_camera -> frame latency on a live server
// (median, p95), frames/s, bytes/frame, and the server's overhead, i.e. the
// latency minus the render and encode times the frame header reports.
#include <iosfwd>
#include <string>

#include "obscura/client/Client.h"

namespace obscura::cli {

struct BenchOptions {
    std::string dataset = "demo:phantom";
    std::string method = "phong";
    int size = 512;  // square viewport
    int jpegQuality = 80;
    int frames = 100;
    int warmup = 5;
};

// Prints the figures; false when the server stops answering.
bool runLatencyBench(client::Client& client, const BenchOptions& options, std::ostream& out);

}  // namespace obscura::cli
