#pragma once
// One or more instances of every message, with values away from the
// defaults so a field an encoder forgets shows up in round trips.
#include <vector>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/ServerMessages.h"

namespace obscura::protocol::test {

std::vector<ClientMessage> clientSamples();
std::vector<ServerMessage> serverSamples();
nlohmann::json sampleMethods();  // a capabilities.methods array like the renderer's

}  // namespace obscura::protocol::test
