#pragma once
// One H.264 encoder of a fixed size, through FFmpeg's libavcodec: NVENC
// (h264_nvenc) when the GPU has it, else libx264 on the CPU. Low-latency
// settings: no B-frames, zero-latency tuning (no lookahead, one access unit
// out per picture in), a VBV of four frames' worth of the rate cap, IDR on
// request. Output is Annex-B with SPS/PPS in-band at every IDR, the form
// WebCodecs takes without an avcC description (PROTOCOL.md section 5.1).
// Not thread-safe: VideoStream serialises its use.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "obscura/util/Result.h"

namespace obscura {

// The server config's video_* keys (docs/server.md; checked there).
struct VideoSettings {
    // "auto" and "h264_nvenc": h264_nvenc if it opens (looked for once per
    // process, logged), else libx264; "libx264": the CPU only.
    std::string codec = "auto";
    int crf = 23;            // libx264 constant rate factor (lower: better, bigger)
    int bitrateKbps = 0;     // average target; 0: quality-driven (CRF) under the cap
    int maxBitrateKbps = 0;  // the cap; 0: 0.3 bits per pixel at `fps`, >= 2 Mbit/s
    int fps = 30;            // the rate the VBV is sized for
    // An IDR at least every this many frames; more come on request.
    int keyframeInterval = 300;
    std::string preset = "veryfast";  // libx264 preset
};

struct VideoPacket {
    std::vector<std::uint8_t> bytes;  // one Annex-B access unit
    bool keyframe = false;
};

class VideoEncoder {
  public:
    ~VideoEncoder();
    VideoEncoder(const VideoEncoder&) = delete;
    VideoEncoder& operator=(const VideoEncoder&) = delete;

    // An encoder for width x height RGBA frames (any size >= 1; odd sizes are
    // padded to even by repeating the last column and row).
    static Result<std::unique_ptr<VideoEncoder>> open(int width, int height,
                                                      const VideoSettings& settings);

    // rgba: top row first, width*height*4 bytes. The first picture is always
    // a keyframe.
    Result<VideoPacket> encode(std::span<const std::uint8_t> rgba, bool forceKeyframe);

    // The link adaptation's share of the opened cap (LinkAdaptation.h),
    // in (0, 1]; never below MIN_ADAPTED_BITRATE. Takes effect at the next
    // frame, without a keyframe.
    void setBitrateFactor(double factor);
    std::int64_t bitrateCap() const;  // bits per second now
    static constexpr std::int64_t MIN_ADAPTED_BITRATE = 150'000;

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    const std::string& codecName() const { return mCodecName; }
    // Whether libx264 (or another built-in H.264 encoder) can be opened at all.
    static bool available();

  private:
    struct Impl;
    explicit VideoEncoder(std::unique_ptr<Impl> impl, int width, int height, std::string name);
    std::unique_ptr<Impl> mImpl;
    int mWidth = 0;
    int mHeight = 0;
    std::string mCodecName;
};

}  // namespace obscura
