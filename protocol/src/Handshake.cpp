#include "obscura/protocol/Handshake.h"

#include <algorithm>
#include <string>

namespace obscura::protocol {

Expected<std::uint32_t> negotiateVersion(const Hello& hello, std::uint32_t serverMin,
                                         std::uint32_t serverMax) {
    const std::uint32_t low = std::max(hello.minProtocolVersion, serverMin);
    const std::uint32_t high = std::min(hello.protocolVersion, serverMax);
    if (low > high)
        return DecodeError{ErrorCode::UnsupportedVersion, "protocol_version",
                           "client speaks versions " + std::to_string(hello.minProtocolVersion) +
                               ".." + std::to_string(hello.protocolVersion) + ", server " +
                               std::to_string(serverMin) + ".." + std::to_string(serverMax),
                           hello.seq};
    return high;
}

Expected<Welcome> makeWelcome(const Hello& hello, Capabilities capabilities, std::string sessionId,
                              std::string server, bool authRequired) {
    auto version = negotiateVersion(hello);
    if (!version) return version.error();
    Welcome welcome;
    welcome.seq = hello.seq;
    welcome.protocolVersion = *version;
    welcome.server = std::move(server);
    welcome.sessionId = std::move(sessionId);
    welcome.authRequired = authRequired;
    welcome.capabilities = std::move(capabilities);
    return welcome;
}

Expected<void> checkWelcome(const Hello& sent, const Welcome& welcome) {
    if (welcome.protocolVersion < sent.minProtocolVersion ||
        welcome.protocolVersion > sent.protocolVersion)
        return DecodeError{ErrorCode::UnsupportedVersion, "protocol_version",
                           "server chose version " + std::to_string(welcome.protocolVersion) +
                               ", outside the offered " + std::to_string(sent.minProtocolVersion) +
                               ".." + std::to_string(sent.protocolVersion),
                           std::nullopt};
    return {};
}

}  // namespace obscura::protocol
