#pragma once
// JSON text <-> ServerMessage. The server encodes, the client library
// decodes, with the same rules as ClientCodec.h; `limits` are the ones the
// client is prepared to accept (defaults until `welcome` says otherwise).
#include <string>
#include <string_view>
#include <vector>

#include "obscura/protocol/DecodeError.h"
#include "obscura/protocol/Decoded.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/Limits.h"
#include "obscura/protocol/ServerMessages.h"

namespace obscura::protocol {

Expected<Decoded<ServerMessage>> decodeServerMessage(std::string_view text,
                                                     const Limits& limits = {});

std::string encodeServerMessage(const ServerMessage& message);

// The wire `type` of every server message, in variant order.
std::vector<std::string_view> serverMessageTypes();

// The `error` reply for a refused input.
ErrorMessage toErrorMessage(const DecodeError& error);

}  // namespace obscura::protocol
