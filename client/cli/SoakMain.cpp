// obscura-soak: well-behaved clients and one hostile client against a live
// server for a set time (a benchmark, not a test). The well-behaved ones turn
// the camera and time each set_camera -> frame; the hostile one cycles
// through HostileClient's attacks. Ends with
//   soak seconds=S clients=N rss_start_mb=A rss_end_mb=B rss_max_mb=C
//        latency_p50_ms=X latency_p95_ms=Y sessions_lost=L hostile_rounds=R
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "HostileClient.h"
#include "Percentile.h"
#include "obscura/client/Client.h"

namespace {

namespace p = obscura::protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// The server's resident set in MiB from /proc (0 without a pid).
double residentMiB(int pid) {
    if (pid <= 0) return 0.0;
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string key;
    while (status >> key) {
        if (key == "VmRSS:") {
            double kib = 0;
            status >> kib;
            return kib / 1024.0;
        }
        status.ignore(4096, '\n');
    }
    return 0.0;
}

struct Shared {
    std::mutex mutex;
    std::vector<double> latencies;
    std::atomic<int> lost{0};
    std::atomic<bool> stop{false};
};

// One well-behaved client: a camera step every 100 ms, waiting for its frame.
void politeClient(const std::string& host, std::uint16_t port, const std::string& dataset, int size,
                  int index, Shared& shared) {
    obscura::client::Client c;
    if (!c.connect(host, port).ok() || !c.handshake().ok()) {
        ++shared.lost;
        return;
    }
    c.send(p::OpenDataset{0, dataset});
    if (!c.waitMessage("dataset_opened", 60s)) {
        ++shared.lost;
        return;
    }
    c.send(p::SetViewport{0, static_cast<std::uint32_t>(size), static_cast<std::uint32_t>(size)});
    double azimuth = index * 40.0;
    while (!shared.stop) {
        p::SetCamera camera;
        // Orbit azimuths must stay in [-360, 360]: wrap the turn.
        azimuth = std::fmod(azimuth + 2.0, 360.0);
        camera.pose = p::Orbit{azimuth, 20.0, 3.0 * size, {0.0, 0.0, 0.0}};
        const auto sentAt = Clock::now();
        const std::uint32_t seq = c.send(camera);
        bool got = false;
        while (!got && Clock::now() - sentAt < 30s) {
            auto item = c.receive(1s);
            if (!item) continue;
            if (auto* m = std::get_if<p::ServerMessage>(&*item)) {
                if (auto* e = std::get_if<p::ErrorMessage>(m))
                    std::fprintf(stderr, "soak: client %d got error %s: %s\n", index,
                                 std::string(p::toString(e->code)).c_str(), e->message.c_str());
                continue;
            }
            auto* frame = std::get_if<obscura::client::ReceivedFrame>(&*item);
            if (!frame) continue;
            c.send(obscura::client::ackOf(*frame));
            got = frame->header.inputSeq >= seq;
        }
        if (!got || c.closed()) {
            std::fprintf(stderr, "soak: client %d lost its session\n", index);
            ++shared.lost;
            return;
        }
        {
            std::lock_guard lock(shared.mutex);
            shared.latencies.push_back(
                std::chrono::duration<double, std::milli>(Clock::now() - sentAt).count());
        }
        std::this_thread::sleep_for(100ms);
    }
}

// Cycles through the attacks until stopped; prints each answer once.
int hostileClient(const std::string& host, std::uint16_t port, const std::string& only,
                  Shared& shared) {
    auto attacks = obscura::cli::hostileAttacks();
    std::erase_if(attacks, [&](const auto& a) { return a.name.find(only) == std::string::npos; });
    std::map<std::string, std::string> answers;
    int rounds = 0;
    while (!shared.stop) {
        for (const auto& attack : attacks) {
            if (shared.stop) break;
            const std::string answer = attack.run(host, port);
            if (answers[attack.name] != answer) {
                answers[attack.name] = answer;
                std::printf("hostile: %-36s -> %s\n", attack.name.c_str(), answer.c_str());
                std::fflush(stdout);
            }
        }
        ++rounds;
    }
    return rounds;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"obscura-soak: polite and hostile clients against a live server"};
    std::string host = "127.0.0.1";
    int port = 8080;
    int seconds = 600;
    int clients = 8;
    int serverPid = 0;
    int size = 256;
    std::string dataset = "demo:phantom:64";
    std::string only;
    app.add_option("--host", host, "Server address (loopback only)");
    app.add_option("--port", port, "Server port")->check(CLI::Range(1, 65535));
    app.add_option("--seconds", seconds, "How long to run (600)")->check(CLI::Range(1, 86400));
    app.add_option("--clients", clients, "Well-behaved clients (8)")->check(CLI::Range(1, 64));
    app.add_option("--server-pid", serverPid, "The server's pid, for its memory (/proc)");
    app.add_option("--size", size, "Viewport side of the polite clients (256)")
        ->check(CLI::Range(16, 2048));
    app.add_option("--dataset", dataset, "Dataset the polite clients open");
    app.add_option("--only", only, "Only the attacks whose name contains this");
    CLI11_PARSE(app, argc, argv);

    Shared shared;
    const auto u16 = static_cast<std::uint16_t>(port);
    std::vector<std::thread> polite;
    for (int i = 0; i < clients; ++i)
        polite.emplace_back(politeClient, host, u16, dataset, size, i, std::ref(shared));
    std::this_thread::sleep_for(3s);  // every polite client has its dataset
    const double rssStart = residentMiB(serverPid);
    double rssMax = rssStart;
    int rounds = 0;
    std::thread hostile([&] { rounds = hostileClient(host, u16, only, shared); });
    const auto end = Clock::now() + std::chrono::seconds(seconds);
    while (Clock::now() < end) {
        std::this_thread::sleep_for(1s);
        rssMax = std::max(rssMax, residentMiB(serverPid));
    }
    shared.stop = true;
    hostile.join();
    for (auto& t : polite) t.join();
    const double rssEnd = residentMiB(serverPid);
    std::printf(
        "soak seconds=%d clients=%d rss_start_mb=%.0f rss_end_mb=%.0f rss_max_mb=%.0f "
        "latency_p50_ms=%.1f latency_p95_ms=%.1f samples=%zu sessions_lost=%d hostile_rounds=%d\n",
        seconds, clients, rssStart, rssEnd, rssMax, obscura::cli::percentile(shared.latencies, 0.5),
        obscura::cli::percentile(shared.latencies, 0.95), shared.latencies.size(),
        shared.lost.load(), rounds);
    return shared.lost == 0 ? 0 : 1;
}
