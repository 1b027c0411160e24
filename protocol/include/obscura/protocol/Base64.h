#pragma once
// Standard base64 (RFC 4648 section 4, with '=' padding) for JSON upload
// chunks. Decoding is strict: no whitespace, no missing padding, no other
// alphabet, so one chunk has exactly one encoding.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace obscura::protocol {

std::string base64Encode(std::span<const std::uint8_t> bytes);
std::optional<std::vector<std::uint8_t>> base64Decode(std::string_view text);

}  // namespace obscura::protocol
