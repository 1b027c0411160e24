#pragma once
// Runs a parsed command script (Script.h) against a server without a window:
// the automation half of obscura-client (--headless --script FILE). Talks to
// the server through the blocking client library on the calling thread; no
// UI is involved, so blocking is fine here.
#include <cstdint>
#include <string>
#include <vector>

#include "Script.h"

namespace obscura::native {

struct ScriptOptions {
    std::string host = "127.0.0.1";
    std::uint16_t port = 8080;
    // How long one command may wait for the server (open, wait_final, ...).
    int timeoutSeconds = 60;
};

// Returns the process exit status: 0 when every command succeeded, 1 after
// the first failure (printed to stderr with its script line).
int runScript(const std::vector<ScriptCommand>& commands, const ScriptOptions& options);

}  // namespace obscura::native
