#pragma once
// Runs obscura-cli scripts (docs/cli.md): one command per line against a
// connected, greeted client; saves every frame it receives under the output
// folder and prints each command's latency.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "obscura/client/Client.h"

namespace obscura::cli {

class ScriptRunner {
  public:
    ScriptRunner(client::Client& client, std::filesystem::path outDir, std::ostream& log);

    // Runs the script; false (after printing why) at the first failing
    // command or unreadable file.
    bool runFile(const std::filesystem::path& script);
    bool runLine(const std::string& line, int lineNumber);

    int framesSaved() const { return mFramesSaved; }

  private:
    using Words = std::vector<std::string>;
    bool open(const Words& w);
    bool camera(const Words& w);
    bool transferFunction(const Words& w);
    bool method(const Words& w);
    bool viewport(const Words& w);
    bool quality(const Words& w);
    bool still(const Words& w);
    bool screenshot(const Words& w);
    bool wait(const Words& w);
    bool pick(const Words& w);
    bool stats(const Words& w);
    bool sleep(const Words& w);

    // Receives (saving and acking frames) until a frame reflecting `seq`
    // with all of `flags` arrives; its latency in ms, or a negative number
    // on timeout or a refusal of `seq`.
    double awaitFrame(std::uint32_t seq, std::uint8_t flags, client::ReceivedFrame* out = nullptr);
    // Handles whatever arrives for `ms` milliseconds.
    void drain(int ms);
    // One incoming item: saves and acks a frame, logs and keeps an error.
    void handle(const client::Incoming& item);
    void saveFrame(const client::ReceivedFrame& frame);
    // The server's preset of that name (list_presets, asked once), or null
    // after logging the names it offers.
    const protocol::TfPreset* findPreset(const std::string& name);

    client::Client& mClient;
    std::filesystem::path mOutDir;
    std::ostream& mLog;
    int mFramesSaved = 0;
    std::optional<protocol::ErrorMessage> mLastError;
    std::optional<std::vector<protocol::TfPreset>> mPresets;
};

}  // namespace obscura::cli
