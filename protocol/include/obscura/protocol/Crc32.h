#pragma once
// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF) — the same function as zlib's crc32(), PNG and gzip, so any
// client can check a frame with a stock library. Used for the pixel checksum
// of lossless frames. crc32("123456789") == 0xCBF43926.
#include <cstdint>
#include <span>
#include <string_view>

namespace obscura::protocol {

// Incremental form, for pixels that arrive row by row.
class Crc32 {
  public:
    void update(std::span<const std::uint8_t> bytes);
    std::uint32_t value() const { return mState ^ 0xFFFFFFFFu; }

  private:
    std::uint32_t mState = 0xFFFFFFFFu;
};

std::uint32_t crc32(std::span<const std::uint8_t> bytes);
std::uint32_t crc32(std::string_view bytes);

}  // namespace obscura::protocol
