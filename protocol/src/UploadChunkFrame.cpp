#include "obscura/protocol/UploadChunkFrame.h"

#include <algorithm>
#include <string>

#include "obscura/protocol/ByteReader.h"
#include "obscura/protocol/Version.h"

namespace obscura::protocol {
namespace {

DecodeError error(ErrorCode code, std::string field, std::string message,
                  std::optional<std::uint32_t> seq = std::nullopt) {
    return DecodeError{code, std::move(field), "upload chunk: " + std::move(message), seq};
}

}  // namespace

std::vector<std::uint8_t> encodeUploadChunkFrame(const UploadChunk& chunk) {
    // Byte offsets are normative: PROTOCOL.md "Binary upload chunks".
    ByteWriter w;
    w.bytes(UPLOAD_CHUNK_MAGIC);                                  // 0
    w.u16(static_cast<std::uint16_t>(PROTOCOL_VERSION));          // 4
    w.u16(static_cast<std::uint16_t>(UPLOAD_CHUNK_HEADER_SIZE));  // 6
    w.u32(chunk.seq);                                             // 8
    w.u32(chunk.uploadId);                                        // 12
    w.u64(chunk.offset);                                          // 16
    w.u32(static_cast<std::uint32_t>(chunk.data.size()));         // 24
    w.u32(0);                                                     // 28 reserved
    w.bytes(chunk.data);
    return w.take();
}

Expected<UploadChunk> decodeUploadChunkFrame(std::span<const std::uint8_t> bytes,
                                             const Limits& limits) {
    ByteReader r(bytes);
    const auto magic = r.bytes(UPLOAD_CHUNK_MAGIC.size());
    const std::uint16_t version = r.u16();
    const std::uint16_t headerSize = r.u16();
    UploadChunk chunk;
    chunk.seq = r.u32();
    chunk.uploadId = r.u32();
    chunk.offset = r.u64();
    const std::uint32_t size = r.u32();
    r.u32();  // reserved
    if (r.failed())
        return error(ErrorCode::BadValue, "",
                     "truncated: " + std::to_string(bytes.size()) + " bytes");
    if (!std::equal(magic.begin(), magic.end(), UPLOAD_CHUNK_MAGIC.begin()))
        return error(ErrorCode::BadValue, "magic",
                     "not an Obscura upload chunk (magic is not OBSU)");
    if (version < MIN_PROTOCOL_VERSION || version > PROTOCOL_VERSION)
        return error(ErrorCode::UnsupportedVersion, "version",
                     "version " + std::to_string(version) + " is not supported", chunk.seq);
    if (headerSize < UPLOAD_CHUNK_HEADER_SIZE || headerSize > bytes.size())
        return error(ErrorCode::BadValue, "header_size", "bad header_size", chunk.seq);
    r.skip(headerSize - UPLOAD_CHUNK_HEADER_SIZE);
    if (size == 0) return error(ErrorCode::BadValue, "size", "empty chunk", chunk.seq);
    if (size > limits.maxUploadChunkBytes)
        return error(ErrorCode::TooLarge, "size", "chunk exceeds the chunk limit", chunk.seq);
    if (chunk.offset > limits.maxUploadBytes || size > limits.maxUploadBytes - chunk.offset)
        return error(ErrorCode::TooLarge, "offset", "chunk ends beyond the upload limit",
                     chunk.seq);
    if (r.remaining() != size)
        return error(ErrorCode::BadValue, "size",
                     "header says " + std::to_string(size) + " bytes, " +
                         std::to_string(r.remaining()) + " follow",
                     chunk.seq);
    const auto data = r.bytes(size);
    chunk.data.assign(data.begin(), data.end());
    return chunk;
}

}  // namespace obscura::protocol
