#include "CliOptions.h"

#include <exception>

namespace obscura::cli {

namespace {

std::optional<Endpoint> parseUrl(const std::string& text) {
    const std::string scheme = "ws://";
    if (text.rfind(scheme, 0) != 0) return std::nullopt;
    const std::string rest = text.substr(scheme.size());
    const auto slash = rest.find('/');
    const std::string authority = rest.substr(0, slash);
    const auto colon = authority.rfind(':');
    if (colon == std::string::npos || colon == 0) return std::nullopt;
    Endpoint url;
    url.host = authority.substr(0, colon);
    try {
        const int port = std::stoi(authority.substr(colon + 1));
        if (port < 1 || port > 65535) return std::nullopt;
        url.port = static_cast<std::uint16_t>(port);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    if (slash != std::string::npos) url.path = rest.substr(slash);
    return url;
}

// The whole of `text` as a number in [lo, hi]; throws otherwise.
double number(const std::string& text, double lo, double hi) {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !(v >= lo && v <= hi)) throw std::out_of_range(text);
    return v;
}

int integer(const std::string& text, int lo, int hi) {
    std::size_t used = 0;
    const int v = std::stoi(text, &used);
    if (used != text.size() || v < lo || v > hi) throw std::out_of_range(text);
    return v;
}

// K=V with V read as JSON when it parses (numbers, true/false), else a string.
void addParameter(nlohmann::json& parameters, const std::string& kv) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument(kv);
    auto value = nlohmann::json::parse(kv.substr(eq + 1), nullptr, false);
    if (value.is_discarded()) value = kv.substr(eq + 1);
    parameters[kv.substr(0, eq)] = std::move(value);
}

// One option with its value; false for an unknown one. Throws on a bad value.
bool apply(CliOptions& o, const std::string& arg, const std::string& v) {
    BenchOptions& b = o.benchOptions;
    HeavyOptions& h = o.fairnessOptions.heavy;
    if (arg == "--url") {
        auto url = parseUrl(v);
        if (!url) throw std::invalid_argument(v);
        o.server = *url;
    } else if (arg == "--reference-url") {
        auto url = parseUrl(v);
        if (!url) throw std::invalid_argument(v);
        o.referenceServer = *url;
    } else if (arg == "--script") {
        o.script = v;
    } else if (arg == "--out") {
        o.outDir = v;
    } else if (arg == "--frames") {
        b.frames = integer(v, 1, 100000);
    } else if (arg == "--size") {
        b.size = integer(v, 1, 8192);
    } else if (arg == "--encoding") {
        b.encoding = v;
    } else if (arg == "--viewport") {
        const auto x = v.find('x');
        if (x == std::string::npos) throw std::invalid_argument(v);
        b.width = integer(v.substr(0, x), 1, 8192);
        b.height = integer(v.substr(x + 1), 1, 8192);
    } else if (arg == "--jpeg-quality") {
        b.jpegQuality = integer(v, 1, 100);
    } else if (arg == "--degrees-per-frame") {
        b.degreesPerFrame = number(v, 0.0, 90.0);
    } else if (arg == "--orbit-distance") {
        b.orbitDistance = number(v, 1e-3, 1e6);
    } else if (arg == "--dataset") {
        b.dataset = v;
    } else if (arg == "--method") {
        b.method = v;
    } else if (arg == "--max-seconds") {
        b.maxSeconds = integer(v, 1, 3600);
    } else if (arg == "--frame-timeout") {
        b.frameTimeoutSeconds = integer(v, 1, 600);
    } else if (arg == "--neighbours") {
        // The server's default max_sessions is 16, the light client included.
        o.fairnessOptions.neighbours = integer(v, 0, 15);
        o.fairness = true;
    } else if (arg == "--heavy-dataset") {
        h.dataset = v;
    } else if (arg == "--heavy-method") {
        h.method = v;
    } else if (arg == "--heavy-param") {
        addParameter(h.parameters, v);
    } else if (arg == "--heavy-size") {
        h.size = integer(v, 1, 8192);
    } else if (arg == "--heavy-still-quality") {
        h.stillQuality = number(v, 0.25, 8.0);
    } else if (arg == "--heavy-interactive-scale") {
        h.interactiveScale = number(v, 0.05, 1.0);
    } else if (arg == "--heavy-camera-ms") {
        h.cameraMs = integer(v, 10, 60000);
    } else if (arg == "--heavy-start") {
        o.fairnessOptions.startSeconds = integer(v, 1, 600);
    } else {
        return false;
    }
    return true;
}

}  // namespace

std::optional<CliOptions> parseCliOptions(int argc, char** argv) {
    CliOptions o;
    bool haveUrl = false;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--bench") {
            o.bench = true;
            continue;
        }
        if (i + 1 >= argc) return std::nullopt;
        try {
            if (!apply(o, arg, argv[++i])) return std::nullopt;
        } catch (const std::exception&) {
            return std::nullopt;
        }
        haveUrl = haveUrl || arg == "--url";
    }
    if (!haveUrl || (o.script.empty() && !o.bench)) return std::nullopt;
    if (o.fairness && !o.bench) return std::nullopt;
    return o;
}

const char* cliUsage() {
    return "usage: obscura-cli --url ws://HOST:PORT[/PATH] --script FILE [--out DIR]\n"
           "       obscura-cli --url ws://HOST:PORT --bench [--frames N] [--size S]"
           " [--dataset ID] [--method NAME] [--max-seconds S] [--frame-timeout S]\n"
           "                   [--encoding jpeg|png|h264 [--viewport WxH] [--jpeg-quality Q]"
           " [--degrees-per-frame D] [--orbit-distance R] [--reference-url URL]]\n"
           "                   [--neighbours N [--heavy-dataset ID] [--heavy-method NAME]"
           " [--heavy-param K=V]... [--heavy-size S]\n"
           "                    [--heavy-still-quality Q] [--heavy-interactive-scale F]"
           " [--heavy-camera-ms MS]"
           " [--heavy-start S]]\n";
}

}  // namespace obscura::cli
