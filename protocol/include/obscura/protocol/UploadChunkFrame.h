#pragma once
// The binary form of upload_chunk (PROTOCOL.md "Binary upload chunks"): a
// fixed little-endian header and the chunk bytes, avoiding base64's 33%.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/Limits.h"

namespace obscura::protocol {

inline constexpr std::array<std::uint8_t, 4> UPLOAD_CHUNK_MAGIC{'O', 'B', 'S', 'U'};
inline constexpr std::size_t UPLOAD_CHUNK_HEADER_SIZE = 32;

std::vector<std::uint8_t> encodeUploadChunkFrame(const UploadChunk& chunk);
Expected<UploadChunk> decodeUploadChunkFrame(std::span<const std::uint8_t> bytes,
                                             const Limits& limits = {});

}  // namespace obscura::protocol
