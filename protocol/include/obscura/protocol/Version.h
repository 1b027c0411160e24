#pragma once
// Protocol version, bumped on any incompatible change of the wire format.
// Compatible additions (new message types, new optional fields, new error
// codes, trailing header bytes) do not bump it; see PROTOCOL.md "Versioning".
#include <cstdint>

namespace obscura::protocol {
inline constexpr int PROTOCOL_VERSION = 1;
// The oldest version this build still speaks; a peer's range must overlap
// [MIN_PROTOCOL_VERSION, PROTOCOL_VERSION].
inline constexpr int MIN_PROTOCOL_VERSION = 1;
}  // namespace obscura::protocol
