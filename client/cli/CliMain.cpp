// obscura-cli: a scriptable Obscura client (docs/cli.md).
//   obscura-cli --url ws://127.0.0.1:PORT --script FILE [--out DIR]
//   obscura-cli --url ws://127.0.0.1:PORT --bench [--frames N] [--size S]
//               [--dataset ID] [--method NAME] [--neighbours N ...]
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "CliOptions.h"
#include "FairnessBench.h"
#include "LatencyBench.h"
#include "ScriptRunner.h"
#include "StreamBench.h"
#include "obscura/client/Client.h"

int main(int argc, char** argv) {
    namespace cli = obscura::cli;
    const auto options = cli::parseCliOptions(argc, argv);
    if (!options) {
        std::cerr << cli::cliUsage();
        return 2;
    }
    const cli::Endpoint& server = options->server;
    if (!options->outDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(options->outDir, ec);
        if (ec) {
            std::cerr << "cannot create " << options->outDir << ": " << ec.message() << "\n";
            return 1;
        }
    }

    obscura::client::Client client;
    if (auto connected = client.connect(server.host, server.port, server.path); !connected) {
        std::cerr << "cannot connect to " << server.host << ":" << server.port << ": "
                  << connected.error() << "\n";
        return 1;
    }
    // This client decodes every encoding (h264 through libavcodec).
    obscura::protocol::Hello hello;
    hello.client = "obscura-cli";
    hello.encodings = {obscura::protocol::Encoding::H264, obscura::protocol::Encoding::Jpeg,
                       obscura::protocol::Encoding::Png, obscura::protocol::Encoding::Raw};
    auto welcome = client.handshake(hello);
    if (!welcome) {
        std::cerr << "handshake refused: " << welcome.error().message << "\n";
        return 1;
    }
    std::cout << "connected: session " << welcome->sessionId << ", protocol "
              << welcome->protocolVersion << "\n";
    bool ok = true;
    if (options->fairness) {
        ok = cli::runFairnessBench(client, server, options->benchOptions, options->fairnessOptions,
                                   std::cout);
    } else if (options->bench && !options->benchOptions.encoding.empty()) {
        ok = cli::runStreamBench(client, options->referenceServer.value_or(server),
                                 options->benchOptions, std::cout);
    } else if (options->bench) {
        ok = cli::runLatencyBench(client, options->benchOptions, std::cout);
    } else {
        cli::ScriptRunner runner(client, options->outDir, std::cout);
        ok = runner.runFile(options->script);
        std::cout << "frames saved: " << runner.framesSaved() << "\n";
    }
    client.send(obscura::protocol::ClientBye{0, "obscura-cli done"});
    client.waitMessage("bye", std::chrono::seconds(5));
    return ok ? 0 : 1;
}
