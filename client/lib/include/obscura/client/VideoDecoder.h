#pragma once
// Decodes an h264 frame stream (PROTOCOL.md section 5.1: one Annex-B access
// unit per frame, no B-frames) to RGBA8 with FFmpeg's libavcodec. Delta
// frames before the first keyframe, or after a decode error, are refused
// until a keyframe comes: the caller sends request_keyframe then.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "obscura/client/Client.h"
#include "obscura/protocol/Expected.h"

namespace obscura::client {

class VideoDecoder {
  public:
    VideoDecoder();
    ~VideoDecoder();
    VideoDecoder(const VideoDecoder&) = delete;
    VideoDecoder& operator=(const VideoDecoder&) = delete;

    // One access unit; `width` x `height` is the frame header's size (the
    // coded picture may be padded beyond it and is cropped to it).
    protocol::Expected<RgbaImage, std::string> decode(std::span<const std::uint8_t> accessUnit,
                                                      bool keyframe, int width, int height);
    // Whether the decoder needs a keyframe before it can show anything.
    bool awaitsKeyframe() const { return mAwaitsKeyframe; }
    // Whether libavcodec's H.264 decoder opened (FFmpeg may be built without).
    bool opened() const;
    // Whether a decoder opens in this process: a client lists h264 in its
    // hello only then (PROTOCOL.md 5.1). Tried once.
    static bool available();

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    bool mAwaitsKeyframe = true;
};

}  // namespace obscura::client
