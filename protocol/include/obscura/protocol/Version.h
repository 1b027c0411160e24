#pragma once
// Protocol version, bumped on any incompatible change of the wire format.
namespace obscura::protocol {
inline constexpr int PROTOCOL_VERSION = 1;
}
