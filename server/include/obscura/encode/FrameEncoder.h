#pragma once
// Turns rendered RGBA8 pixels into a frame payload (JPEG, PNG or raw). Runs
// on the encode worker, never on the GL thread, so a slow encode does not
// stall rendering for other sessions.
#include <cstdint>
#include <span>
#include <vector>

#include "obscura/protocol/Types.h"
#include "obscura/util/Result.h"

namespace obscura {

class FrameEncoder {
  public:
    FrameEncoder();
    ~FrameEncoder();
    FrameEncoder(const FrameEncoder&) = delete;
    FrameEncoder& operator=(const FrameEncoder&) = delete;

    // rgba is top row first, width*height*4 bytes.
    Result<std::vector<std::uint8_t>> encode(std::span<const std::uint8_t> rgba, int width,
                                             int height, protocol::Encoding encoding,
                                             int jpegQuality);

  private:
    Result<std::vector<std::uint8_t>> encodeJpeg(std::span<const std::uint8_t> rgba, int width,
                                                 int height, int quality);
    void* mCompressor = nullptr;  // tjhandle, reused: creating one costs more than a small encode
};

// PNG through OpenImageIO (RGBA8).
Result<std::vector<std::uint8_t>> encodePng(std::span<const std::uint8_t> rgba, int width,
                                            int height);
// A PNG this server wrote back to RGBA8 pixels (top row first), for the
// annotated copy of a screenshot; fails unless it is exactly width x height.
Result<std::vector<std::uint8_t>> decodePng(std::span<const std::uint8_t> png, int width,
                                            int height);

}  // namespace obscura
