#pragma once
// The heavy neighbours of obscura-cli --bench --neighbours N (issue 16):
// clients that load a server as hard as a user can while playing by the
// rules. Each opens a large volume in a huge viewport with a costly method,
// asks for lossless frames and fine stills, turns the camera every few
// hundred milliseconds and reads and acknowledges every frame, so the server
// never stalls on it. Each runs on its own thread with its own connection.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace obscura::cli {

struct Endpoint {
    std::string host;
    std::uint16_t port = 0;
    std::string path = "/";
};

struct HeavyOptions {
    std::string dataset = "demo:phantom:256";
    std::string method = "reference-ao";
    nlohmann::json parameters = nlohmann::json::object();  // of the method
    int size = 4096;                                       // square viewport
    double stillQuality = 4.0;
    double interactiveScale = 0.5;  // the protocol default: 2048² frames of a 4096² viewport
    int cameraMs = 200;             // a new camera this often
};

// What one heavy client did; written by its thread, read by the bench.
struct HeavyCounters {
    std::atomic<bool> ended{false};  // the thread is done (stopped or failed)
    std::atomic<std::uint64_t> frames{0};
    std::atomic<std::uint64_t> bytes{0};
    std::atomic<std::uint64_t> renderUs{0};  // sums of the frame headers' times
    std::atomic<std::uint64_t> encodeUs{0};
    std::atomic<std::uint64_t> errors{0};  // error messages and undecodable input

    void fail(std::string why);
    std::string failure() const;  // empty unless it ended on its own

  private:
    mutable std::mutex mMutex;
    std::string mFailure;
};

// Runs heavy client `index` until `stop` is set or `limit` has passed.
// Never throws: failures go to counters.fail().
void runHeavyClient(const Endpoint& endpoint, const HeavyOptions& options, int index,
                    const std::atomic<bool>& stop, std::chrono::seconds limit,
                    HeavyCounters& counters) noexcept;

// N heavy clients on their threads; the destructor stops and joins them.
class HeavyClients {
  public:
    HeavyClients(const Endpoint& endpoint, const HeavyOptions& options, int count,
                 std::chrono::seconds limit);
    ~HeavyClients();
    HeavyClients(const HeavyClients&) = delete;
    HeavyClients& operator=(const HeavyClients&) = delete;

    // Waits until every client has had a frame (its load is on the
    // server) or has ended, at most `timeout`; how many have had one.
    int waitLoaded(std::chrono::seconds timeout) const;
    // Frames received by each client so far.
    std::vector<std::uint64_t> frames() const;
    const std::vector<std::unique_ptr<HeavyCounters>>& counters() const { return mCounters; }
    void stop();  // stops and joins; idempotent

  private:
    std::atomic<bool> mStop{false};
    std::vector<std::unique_ptr<HeavyCounters>> mCounters;
    std::vector<std::thread> mThreads;
};

}  // namespace obscura::cli
