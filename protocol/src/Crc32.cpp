#include "obscura/protocol/Crc32.h"

#include <array>

namespace obscura::protocol {
namespace {

constexpr std::array<std::uint32_t, 256> makeTable() {
    std::array<std::uint32_t, 256> table{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        table[i] = c;
    }
    return table;
}

constexpr std::array<std::uint32_t, 256> TABLE = makeTable();

}  // namespace

void Crc32::update(std::span<const std::uint8_t> bytes) {
    std::uint32_t c = mState;
    for (const std::uint8_t b : bytes) c = TABLE[(c ^ b) & 0xFFu] ^ (c >> 8);
    mState = c;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
    Crc32 crc;
    crc.update(bytes);
    return crc.value();
}

std::uint32_t crc32(std::string_view bytes) {
    return crc32(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                               bytes.size()));
}

}  // namespace obscura::protocol
