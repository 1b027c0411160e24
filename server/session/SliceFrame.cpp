#include "obscura/session/SliceFrame.h"

#include <chrono>

#include "obscura/encode/FrameEncoder.h"
#include "obscura/protocol/Crc32.h"
#include "obscura/protocol/FrameHeader.h"

namespace obscura {

namespace {

std::uint32_t microsSince(std::chrono::steady_clock::time_point start) {
    return static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                          std::chrono::steady_clock::now() - start)
                                          .count());
}

}  // namespace

Result<FrameBytes> renderSliceFrame(const Volume& volume, const SliceJob& job,
                                    protocol::Encoding encoding, int jpegQuality,
                                    const SliceLimits& limits) {
    const auto start = std::chrono::steady_clock::now();
    auto image = renderSlice(volume, job.request, limits);
    if (!image) return image.error();
    const std::uint32_t renderUs = microsSince(start);
    const std::vector<std::uint8_t> rgba = image->toRgba();
    const auto encodeStart = std::chrono::steady_clock::now();
    FrameEncoder encoder;
    auto payload = encoder.encode(rgba, image->width(), image->height(), encoding, jpegQuality);
    if (!payload) return payload.error();
    protocol::FrameHeader h;
    h.headerSize = static_cast<std::uint16_t>(protocol::FRAME_HEADER_VIEWS_SIZE);
    h.viewId = job.viewId;
    h.frameId = job.frameId;
    h.inputSeq = job.inputSeq;
    h.width = static_cast<std::uint32_t>(image->width());
    h.height = static_cast<std::uint32_t>(image->height());
    h.encoding = encoding;
    h.flags = protocol::FRAME_FINAL;
    if (encoding != protocol::Encoding::Jpeg) {
        h.flags |= protocol::FRAME_CHECKSUM;
        h.checksum = protocol::crc32(rgba);
    }
    h.renderUs = renderUs;
    h.encodeUs = microsSince(encodeStart);
    return std::make_shared<const std::vector<std::uint8_t>>(protocol::encodeFrame(h, *payload));
}

}  // namespace obscura
