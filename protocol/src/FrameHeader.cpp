#include "obscura/protocol/FrameHeader.h"

#include <algorithm>
#include <string>

#include "obscura/protocol/ByteReader.h"
#include "obscura/protocol/Crc32.h"

namespace obscura::protocol {
namespace {

DecodeError error(ErrorCode code, std::string field, std::string message) {
    return DecodeError{code, std::move(field), "frame header: " + std::move(message), std::nullopt};
}

}  // namespace

std::vector<std::uint8_t> encodeFrameHeader(const FrameHeader& h) {
    // Byte offsets are normative: PROTOCOL.md "Frames".
    const bool views = h.headerSize >= FRAME_HEADER_VIEWS_SIZE;
    const std::size_t size = views ? FRAME_HEADER_VIEWS_SIZE : FRAME_HEADER_SIZE;
    ByteWriter w;
    w.bytes(FRAME_MAGIC);                         // 0
    w.u16(h.version);                             // 4
    w.u16(static_cast<std::uint16_t>(size));      // 6
    w.u32(h.frameId);                             // 8
    w.u32(h.inputSeq);                            // 12
    w.u32(h.width);                               // 16
    w.u32(h.height);                              // 20
    w.u8(static_cast<std::uint8_t>(h.encoding));  // 24
    w.u8(h.flags);                                // 25
    w.u16(h.pass);                                // 26
    w.u32(h.renderUs);                            // 28
    w.u32(h.encodeUs);                            // 32
    w.u32(h.checksum);                            // 36
    w.u32(h.payloadSize);                         // 40
    w.u16(h.passCount);                           // 44
    w.u16(0);                                     // 46 reserved
    if (views) {
        w.u16(h.viewId);  // 48
        w.u16(0);         // 50 reserved
    }
    const auto bytes = w.data();
    return std::vector<std::uint8_t>(bytes.begin(),
                                     bytes.begin() + static_cast<std::ptrdiff_t>(size));
}

std::vector<std::uint8_t> encodeFrame(FrameHeader header, std::span<const std::uint8_t> payload) {
    header.payloadSize = static_cast<std::uint32_t>(payload.size());
    const auto head = encodeFrameHeader(header);
    std::vector<std::uint8_t> out;
    out.reserve(head.size() + payload.size());
    out.insert(out.end(), head.begin(), head.end());
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

Expected<FrameHeader> decodeFrameHeader(std::span<const std::uint8_t> bytes, const Limits& limits) {
    ByteReader r(bytes);
    const auto magic = r.bytes(FRAME_MAGIC.size());
    FrameHeader h;
    h.version = r.u16();
    h.headerSize = r.u16();
    if (r.failed())
        return error(ErrorCode::BadValue, "",
                     "truncated: " + std::to_string(bytes.size()) + " bytes");
    if (!std::equal(magic.begin(), magic.end(), FRAME_MAGIC.begin()))
        return error(ErrorCode::BadValue, "magic", "not an Obscura frame (magic is not OBSF)");
    if (h.version < MIN_PROTOCOL_VERSION || h.version > PROTOCOL_VERSION)
        return error(ErrorCode::UnsupportedVersion, "version",
                     "version " + std::to_string(h.version) + " is not supported");
    if (h.headerSize < FRAME_HEADER_SIZE)
        return error(ErrorCode::BadValue, "header_size",
                     "header_size " + std::to_string(h.headerSize) + " is below " +
                         std::to_string(FRAME_HEADER_SIZE));
    if (bytes.size() < h.headerSize)
        return error(ErrorCode::BadValue, "",
                     "truncated: " + std::to_string(bytes.size()) + " of " +
                         std::to_string(h.headerSize) + " bytes");
    h.frameId = r.u32();
    h.inputSeq = r.u32();
    h.width = r.u32();
    h.height = r.u32();
    const std::uint8_t encoding = r.u8();
    h.flags = r.u8();
    h.pass = r.u16();
    h.renderUs = r.u32();
    h.encodeUs = r.u32();
    h.checksum = r.u32();
    h.payloadSize = r.u32();
    h.passCount = r.u16();
    r.u16();  // reserved; ignored so a later version may use it
    if (h.headerSize >= FRAME_HEADER_VIEWS_SIZE) {
        h.viewId = r.u16();
        r.u16();  // reserved
    }
    if (r.failed()) return error(ErrorCode::Internal, "", "reader overran a checked size");

    if (encoding > static_cast<std::uint8_t>(Encoding::H264))
        return error(ErrorCode::BadValue, "encoding",
                     "unknown encoding " + std::to_string(encoding));
    h.encoding = static_cast<Encoding>(encoding);
    if (h.width == 0 || h.width > limits.maxViewport)
        return error(ErrorCode::OutOfRange, "width",
                     "width must be in [1, " + std::to_string(limits.maxViewport) + "]");
    if (h.height == 0 || h.height > limits.maxViewport)
        return error(ErrorCode::OutOfRange, "height",
                     "height must be in [1, " + std::to_string(limits.maxViewport) + "]");
    const std::uint64_t pixels = std::uint64_t{h.width} * h.height;
    if (pixels > limits.maxPixels)
        return error(ErrorCode::TooLarge, "width", "width*height exceeds the pixel limit");
    if (h.payloadSize > limits.maxFramePayloadBytes())
        return error(ErrorCode::TooLarge, "payload_size", "payload exceeds the frame limit");
    if (h.encoding == Encoding::Raw && h.payloadSize != pixels * 4)
        return error(ErrorCode::BadValue, "payload_size",
                     "raw payload must be width*height*4 bytes");
    if ((h.flags & FRAME_CHECKSUM) && isLossy(h.encoding))
        return error(ErrorCode::BadValue, "flags", "a lossy frame cannot carry a pixel checksum");
    if (h.passCount > 0 && h.pass >= h.passCount)
        return error(ErrorCode::BadValue, "pass", "pass must be below pass_count");
    return h;
}

Expected<FrameView> decodeFrame(std::span<const std::uint8_t> bytes, const Limits& limits) {
    auto header = decodeFrameHeader(bytes, limits);
    if (!header) return header.error();
    const std::size_t payloadBytes = bytes.size() - header->headerSize;
    if (payloadBytes != header->payloadSize)
        return error(ErrorCode::BadValue, "payload_size",
                     "header says " + std::to_string(header->payloadSize) + " payload bytes, " +
                         std::to_string(payloadBytes) + " follow");
    return FrameView{*header, bytes.subspan(header->headerSize)};
}

bool checksumMatches(const FrameHeader& header, std::span<const std::uint8_t> rgba) {
    if (!(header.flags & FRAME_CHECKSUM)) return true;
    if (rgba.size() != std::size_t{header.width} * header.height * 4) return false;
    return crc32(rgba) == header.checksum;
}

}  // namespace obscura::protocol
