#pragma once
// JSON text <-> ClientMessage. The server decodes, the client library
// encodes. Decoding checks everything one message can get wrong (PROTOCOL.md
// field tables): size, syntax, type, seq, field types, NaN/Inf, ranges and
// the limits; it never throws.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/Decoded.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/Limits.h"

namespace obscura::protocol {

Expected<Decoded<ClientMessage>> decodeClientMessage(std::string_view text,
                                                     const Limits& limits = {});

// Compact JSON text; strings that are not UTF-8 are repaired with U+FFFD.
std::string encodeClientMessage(const ClientMessage& message);

// The wire `type` of every client message, in variant order.
std::vector<std::string_view> clientMessageTypes();

}  // namespace obscura::protocol
