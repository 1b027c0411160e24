#pragma once
// On-screen statistics of the window: input-to-frame latency,
// the server's render/encode times and frame sizes, smoothed so they can be
// read while they change. The frame rate is RemoteSession's (FrameRate.h):
// frames received, not shown.
#include <chrono>
#include <cstdint>
#include <string>

#include "obscura/protocol/FrameHeader.h"

namespace obscura::native {

class ViewerStats {
  public:
    using Clock = std::chrono::steady_clock;

    void frameShown(const protocol::FrameHeader& header, std::size_t payloadBytes,
                    double frameDecodeMs, const std::string& frameCodec, Clock::time_point) {
        renderMs = smooth(renderMs, header.renderUs / 1000.0);
        decodeMs = smooth(decodeMs, frameDecodeMs);
        codec = frameCodec;
        encodeMs = smooth(encodeMs, header.encodeUs / 1000.0);
        bytesPerFrame = smooth(bytesPerFrame, static_cast<double>(payloadBytes));
        width = header.width;
        height = header.height;
        flags = header.flags;
        ++framesShown;
    }
    void latencyMeasured(double milliseconds) {
        latencyMs = smooth(latencyMs, milliseconds);
        lastLatencyMs = milliseconds;
    }

    double latencyMs = 0.0;
    double lastLatencyMs = 0.0;
    double renderMs = 0.0;
    double encodeMs = 0.0;
    double decodeMs = 0.0;  // here, on the network thread
    std::string codec;      // of the frame shown
    double bytesPerFrame = 0.0;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::uint8_t flags = 0;
    std::uint64_t framesShown = 0;

  private:
    // Exponential moving average; the first sample is taken as is.
    double smooth(double average, double sample) const {
        return framesShown == 0 && average == 0.0 ? sample : 0.8 * average + 0.2 * sample;
    }
};

}  // namespace obscura::native
