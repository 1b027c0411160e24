#include "Script.h"

#include <charconv>
#include <sstream>

namespace obscura::native {
namespace {

struct VerbSpec {
    std::string_view verb;
    std::size_t minArgs;
    std::size_t maxArgs;
    std::string_view usage;
};

constexpr std::size_t MANY = 64;

constexpr VerbSpec VERBS[] = {
    {"connect", 2, 2, "connect HOST PORT"},
    {"open", 1, 1, "open DATASET_ID"},
    {"viewport", 2, 2, "viewport WIDTH HEIGHT"},
    {"camera", 1, 6, "camera home | camera AZIMUTH ELEVATION DISTANCE [TX TY TZ]"},
    {"orbit", 2, 2, "orbit DELTA_AZIMUTH DELTA_ELEVATION"},
    {"pan", 2, 2, "pan RIGHT UP (in orbit distances)"},
    {"zoom", 1, 1, "zoom FACTOR (2 halves the distance)"},
    {"projection", 1, 1, "projection perspective|orthographic"},
    {"method", 1, MANY, "method NAME [PARAM=VALUE ...]"},
    {"tf", 1, 1, "tf PRESET"},
    {"light", 3, 4, "light DX DY DZ [INTENSITY]"},
    {"quality", 1, 5,
     "quality KEY=VALUE ... (encoding, jpeg_quality, interactive_scale, "
     "still_quality, still_passes)"},
    {"wait_final", 0, 1, "wait_final [TIMEOUT_SECONDS]"},
    {"wait_frame", 0, 1, "wait_frame [TIMEOUT_SECONDS]"},
    {"save", 1, 1, "save FILE.png"},
    {"screenshot", 1, 1, "screenshot FILE.png"},
    {"sleep", 1, 1, "sleep MILLISECONDS"},
    {"stats", 0, 0, "stats"},
};

bool isNumber(const std::string& word) {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    return ec == std::errc() && end == word.data() + word.size();
}

// Which arguments must be numbers, per verb (all, or none).
bool numericArgs(std::string_view verb) {
    return verb == "viewport" || verb == "orbit" || verb == "pan" || verb == "zoom" ||
           verb == "light" || verb == "sleep" || verb == "wait_final" || verb == "wait_frame";
}

}  // namespace

protocol::Expected<std::vector<ScriptCommand>, std::string> parseScript(std::string_view text) {
    std::vector<ScriptCommand> commands;
    std::istringstream lines{std::string(text)};
    std::string line;
    int number = 0;
    while (std::getline(lines, line)) {
        ++number;
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        ScriptCommand command;
        command.line = number;
        if (!(words >> command.verb)) continue;
        for (std::string word; words >> word;) command.args.push_back(word);
        const std::string where = "script line " + std::to_string(number) + ": ";
        const VerbSpec* spec = nullptr;
        for (const VerbSpec& v : VERBS)
            if (v.verb == command.verb) spec = &v;
        if (spec == nullptr) return where + "unknown command '" + command.verb + "'";
        if (command.args.size() < spec->minArgs || command.args.size() > spec->maxArgs)
            return where + "usage: " + std::string(spec->usage);
        const bool numeric =
            numericArgs(command.verb) || (command.verb == "camera" && command.args[0] != "home");
        if (numeric)
            for (const std::string& arg : command.args)
                if (!isNumber(arg)) return where + "'" + arg + "' is not a number";
        if (command.verb == "camera" && command.args[0] != "home" && command.args.size() != 3 &&
            command.args.size() != 6)
            return where + "usage: " + std::string(spec->usage);
        if (command.verb == "camera" && command.args[0] == "home" && command.args.size() != 1)
            return where + "usage: " + std::string(spec->usage);
        if (command.verb == "method" || command.verb == "quality")
            for (std::size_t i = command.verb == "method" ? 1 : 0; i < command.args.size(); ++i)
                if (command.args[i].find('=') == std::string::npos ||
                    command.args[i].front() == '=')
                    return where + "'" + command.args[i] + "' must be KEY=VALUE";
        commands.push_back(std::move(command));
    }
    return commands;
}

}  // namespace obscura::native
