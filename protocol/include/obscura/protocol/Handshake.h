#pragma once
// Version negotiation (PROTOCOL.md "Session"): the client's hello names the
// range it speaks, the server answers with the highest common version or an
// unsupported_version error; the client checks the welcome it gets.
#include <cstdint>
#include <string>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/ServerMessages.h"
#include "obscura/protocol/Version.h"

namespace obscura::protocol {

// Server side: the version to speak with this client.
Expected<std::uint32_t> negotiateVersion(const Hello& hello,
                                         std::uint32_t serverMin = MIN_PROTOCOL_VERSION,
                                         std::uint32_t serverMax = PROTOCOL_VERSION);

// Server side: a welcome answering hello with the negotiated version.
Expected<Welcome> makeWelcome(const Hello& hello, Capabilities capabilities, std::string sessionId,
                              std::string server = "obscura", bool authRequired = false);

// Client side: whether the welcome's version is one this client offered.
Expected<void> checkWelcome(const Hello& sent, const Welcome& welcome);

}  // namespace obscura::protocol
