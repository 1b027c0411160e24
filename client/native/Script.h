#pragma once
// The command script of --headless --script FILE (docs/native-client.md):
// one command per line, words separated by blanks, '#' starts a comment.
// Parsed and checked completely before anything is sent, so a typo on line
// 20 fails at once instead of after a minute of rendering.
#include <string>
#include <string_view>
#include <vector>

#include "obscura/protocol/Expected.h"

namespace obscura::native {

struct ScriptCommand {
    int line = 0;
    std::string verb;
    std::vector<std::string> args;
};

// Errors read "script line N: ...".
protocol::Expected<std::vector<ScriptCommand>, std::string> parseScript(std::string_view text);

}  // namespace obscura::native
