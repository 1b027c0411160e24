#pragma once
// obscura-cli's command line (docs/cli.md).
#include <filesystem>
#include <optional>
#include <string>

#include "FairnessBench.h"
#include "HeavyClient.h"
#include "LatencyBench.h"

namespace obscura::cli {

struct CliOptions {
    Endpoint server;
    // --reference-url: where the stream bench's raw reference session
    // connects (an unshaped path to the same server); default: --url.
    std::optional<Endpoint> referenceServer;
    std::string script;
    std::filesystem::path outDir;
    bool bench = false;
    BenchOptions benchOptions;
    bool fairness = false;  // --neighbours given: the fairness bench
    FairnessOptions fairnessOptions;
};

// nullopt on a bad or missing argument (the caller prints the usage).
std::optional<CliOptions> parseCliOptions(int argc, char** argv);

const char* cliUsage();

}  // namespace obscura::cli
