#pragma once
// Turns one connection's frames into pictures, in arrival order (PROTOCOL.md
// section 5.1): h264 through one client::VideoDecoder for the whole stream,
// the still encodings through decodeFrameImage. It notices when the stream
// breaks (a decode error; a delta frame after a gap in frame ids, i.e. a
// frame the server dropped; a delta frame before the first keyframe), skips
// delta frames until a keyframe comes, and says once per break that the
// client should send request_keyframe.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "FrameImage.h"
#include "obscura/client/VideoDecoder.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/FrameHeader.h"

namespace obscura::native {

// The encodings this client decodes, for hello.encodings: h264 only when
// libavcodec's decoder opens here.
std::vector<protocol::Encoding> decodableEncodings();

// `wanted` if the server offers it and this client decodes it, else jpeg
// (every server sends jpeg): the fallback when h264 is not possible.
protocol::Encoding usableEncoding(protocol::Encoding wanted,
                                  const std::vector<protocol::Encoding>& offered);

class StreamDecoder {
  public:
    // The picture; an empty optional for a delta frame skipped while the
    // stream waits for a keyframe (not an error: the keyframe is asked for).
    protocol::Expected<std::optional<RgbaImage>, std::string> decode(
        const protocol::FrameHeader& header, std::span<const std::uint8_t> payload);
    // True once after each break of the stream: send request_keyframe now.
    bool takeKeyframeRequest();

    // Of the newest decoded frame: the wall time decode() took and what
    // decoded it ("h264 (libavcodec)", "jpeg", ...).
    double lastDecodeMs() const { return mLastDecodeMs; }
    const std::string& lastCodec() const { return mLastCodec; }
    std::uint64_t keyframeRequests() const { return mKeyframeRequests; }

  private:
    protocol::Expected<std::optional<RgbaImage>, std::string> decodeVideo(
        const protocol::FrameHeader& header, std::span<const std::uint8_t> payload, bool gap);
    void streamBroke();

    std::unique_ptr<client::VideoDecoder> mVideo;  // opened at the first h264 frame
    std::optional<std::uint32_t> mLastFrameId;
    bool mWantKeyframe = false;  // a request to send (takeKeyframeRequest)
    bool mAsked = false;         // sent for the current break
    double mLastDecodeMs = 0.0;
    std::string mLastCodec;
    std::uint64_t mKeyframeRequests = 0;
};

}  // namespace obscura::native
