#pragma once
// The video stream of one session's 3D view: its encoder (opened at the
// first frame, reopened when the rendered size changes) and whether the
// next access unit must be a keyframe. Lives with the session; the encoder
// pool runs one job of a session at a time, in order, so frames enter the
// encoder in the order they were rendered. The lock only makes
// requestKeyframe() (any thread) safe against a running encode.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <utility>

#include "obscura/encode/VideoEncoder.h"

namespace obscura {

class VideoStream {
  public:
    explicit VideoStream(VideoSettings settings = {}) : mSettings(std::move(settings)) {}

    // The settings the next encoder opens with (the server config's).
    void configure(VideoSettings settings) {
        std::lock_guard lock(mMutex);
        mSettings = std::move(settings);
    }

    // Any thread: a viewer joined, a frame was lost, or the client asked.
    void requestKeyframe() { mKeyframeWanted = true; }

    // Encode worker. A failure leaves no encoder behind: the next frame
    // opens a new one and starts with a keyframe.
    // bitrateFactor: the link adaptation's share of the encoder's cap.
    Result<VideoPacket> encode(std::span<const std::uint8_t> rgba, int width, int height,
                               double bitrateFactor = 1.0);

    // The codec in use ("libx264", "h264_nvenc"), empty before the first frame.
    std::string codecName() const;
    // The bitrate cap in use, in kbit/s (0 before the first frame).
    std::uint32_t bitrateKbps() const;

  private:
    VideoSettings mSettings;
    std::atomic<bool> mKeyframeWanted{true};
    std::atomic<std::uint32_t> mBitrateKbps{0};  // read without the encode's lock
    mutable std::mutex mMutex;
    std::unique_ptr<VideoEncoder> mEncoder;
};

}  // namespace obscura
