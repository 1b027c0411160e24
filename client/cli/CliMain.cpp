// obscura-cli: a scriptable Obscura client (docs/cli.md).
//   obscura-cli --url ws://127.0.0.1:PORT --script FILE [--out DIR]
//   obscura-cli --url ws://127.0.0.1:PORT --bench [--frames N] [--size S]
//               [--dataset ID] [--method NAME]
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "LatencyBench.h"
#include "ScriptRunner.h"
#include "obscura/client/Client.h"

namespace {

struct Url {
    std::string host;
    std::uint16_t port = 0;
    std::string path = "/";
};

std::optional<Url> parseUrl(const std::string& text) {
    const std::string scheme = "ws://";
    if (text.rfind(scheme, 0) != 0) return std::nullopt;
    const std::string rest = text.substr(scheme.size());
    const auto slash = rest.find('/');
    const std::string authority = rest.substr(0, slash);
    const auto colon = authority.rfind(':');
    if (colon == std::string::npos || colon == 0) return std::nullopt;
    Url url;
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

int usage() {
    std::cerr << "usage: obscura-cli --url ws://HOST:PORT[/PATH] --script FILE [--out DIR]\n"
                 "       obscura-cli --url ws://HOST:PORT --bench [--frames N] [--size S]"
                 " [--dataset ID] [--method NAME]\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::optional<Url> url;
    std::string script;
    std::filesystem::path outDir;
    bool bench = false;
    obscura::cli::BenchOptions benchOptions;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto next = [&]() -> std::optional<std::string> {
            if (i + 1 >= argc) return std::nullopt;
            return std::string(argv[++i]);
        };
        std::optional<std::string> value;
        if (arg == "--bench") {
            bench = true;
            continue;
        }
        if (!(value = next())) return usage();
        try {
            if (arg == "--url")
                url = parseUrl(*value);
            else if (arg == "--script")
                script = *value;
            else if (arg == "--out")
                outDir = *value;
            else if (arg == "--frames")
                benchOptions.frames = std::max(1, std::stoi(*value));
            else if (arg == "--size")
                benchOptions.size = std::max(1, std::stoi(*value));
            else if (arg == "--dataset")
                benchOptions.dataset = *value;
            else if (arg == "--method")
                benchOptions.method = *value;
            else
                return usage();
        } catch (const std::exception&) {
            return usage();
        }
    }
    if (!url || (script.empty() && !bench)) return usage();
    if (!outDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(outDir, ec);
        if (ec) {
            std::cerr << "cannot create " << outDir << ": " << ec.message() << "\n";
            return 1;
        }
    }

    obscura::client::Client client;
    if (auto connected = client.connect(url->host, url->port, url->path); !connected) {
        std::cerr << "cannot connect to " << url->host << ":" << url->port << ": "
                  << connected.error() << "\n";
        return 1;
    }
    auto welcome = client.handshake();
    if (!welcome) {
        std::cerr << "handshake refused: " << welcome.error().message << "\n";
        return 1;
    }
    std::cout << "connected: session " << welcome->sessionId << ", protocol "
              << welcome->protocolVersion << "\n";
    bool ok = true;
    if (bench) {
        ok = obscura::cli::runLatencyBench(client, benchOptions, std::cout);
    } else {
        obscura::cli::ScriptRunner runner(client, outDir, std::cout);
        ok = runner.runFile(script);
        std::cout << "frames saved: " << runner.framesSaved() << "\n";
    }
    client.send(obscura::protocol::ClientBye{0, "obscura-cli done"});
    client.waitMessage("bye", std::chrono::seconds(5));
    return ok ? 0 : 1;
}
