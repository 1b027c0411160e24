#include "HeavyClient.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <variant>

#include "obscura/client/Client.h"

namespace obscura::cli {

namespace p = protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

void HeavyCounters::fail(std::string why) {
    std::lock_guard lock(mMutex);
    if (mFailure.empty()) mFailure = std::move(why);
}

std::string HeavyCounters::failure() const {
    std::lock_guard lock(mMutex);
    return mFailure;
}

namespace {

// Counts and acks a frame, counts (and prints the first few) errors.
void handle(client::Client& c, const client::Incoming& item, int index, HeavyCounters& counters) {
    if (const auto* frame = std::get_if<client::ReceivedFrame>(&item)) {
        c.send(client::ackOf(*frame));
        counters.frames += 1;
        counters.bytes += frame->payload.size() + p::FRAME_HEADER_SIZE;
        counters.renderUs += frame->header.renderUs;
        counters.encodeUs += frame->header.encodeUs;
        return;
    }
    std::string what;
    if (const auto* m = std::get_if<p::ServerMessage>(&item)) {
        const auto* e = std::get_if<p::ErrorMessage>(m);
        if (!e) return;
        what = std::string(p::toString(e->code)) + ": " + e->message;
    } else {
        what = "undecodable message";
    }
    if (++counters.errors <= 3) std::fprintf(stderr, "heavy %d: %s\n", index, what.c_str());
}

// Opens the dataset; the side of its bounding box in mm, or a negative
// number after counters.fail().
double openDataset(client::Client& c, const HeavyOptions& o, const std::atomic<bool>& stop,
                   HeavyCounters& counters) {
    const std::uint32_t seq = c.send(p::OpenDataset{0, o.dataset});
    const auto deadline = Clock::now() + 120s;
    while (!stop && Clock::now() < deadline) {
        auto item = c.receive(100ms);
        if (!item) {
            if (c.closed()) break;
            continue;
        }
        const auto* m = std::get_if<p::ServerMessage>(&*item);
        if (const auto* opened = m ? std::get_if<p::DatasetOpened>(m) : nullptr) {
            const auto& d = opened->dataset;
            return std::max(
                {d.dims[0] * d.spacing[0], d.dims[1] * d.spacing[1], d.dims[2] * d.spacing[2]});
        }
        if (const auto* e = m ? std::get_if<p::ErrorMessage>(m) : nullptr; e && e->seq == seq) {
            counters.fail("open " + o.dataset + ": " + e->message);
            return -1.0;
        }
    }
    counters.fail(c.closed() ? "closed while opening " + o.dataset : "no dataset_opened");
    return -1.0;
}

void configure(client::Client& c, const HeavyOptions& o) {
    p::SetMethod method;
    method.name = o.method;
    method.parameters = o.parameters;
    c.send(method);
    const auto side = static_cast<std::uint32_t>(o.size);
    c.send(p::SetViewport{0, side, side});
    p::SetQuality quality;
    quality.interactiveScale = o.interactiveScale;
    quality.stillQuality = o.stillQuality;
    quality.encoding = p::Encoding::Png;
    c.send(quality);
}

// A camera every o.cameraMs; everything that arrives is read and frames
// acked, so flow control never holds the server back on this client.
void turnAndRead(client::Client& c, const HeavyOptions& o, int index, double extent,
                 const std::atomic<bool>& stop, Clock::time_point end, HeavyCounters& counters) {
    const auto period = std::chrono::milliseconds(o.cameraMs);
    auto nextCamera = Clock::now();
    double azimuth = 40.0 * index;
    while (!stop && Clock::now() < end) {
        const auto now = Clock::now();
        if (now >= nextCamera) {
            azimuth = std::fmod(azimuth + 5.0, 360.0);  // the server takes [-360, 360]
            p::SetCamera camera;
            camera.pose = p::Orbit{azimuth, 20.0, 2.6 * extent, {0.0, 0.0, 0.0}};
            c.send(camera);
            nextCamera = std::max(nextCamera + period, now);
        }
        // Short waits, so a stop is seen within 50 ms.
        const auto wait = std::clamp(
            std::chrono::duration_cast<std::chrono::milliseconds>(nextCamera - Clock::now()), 1ms,
            50ms);
        if (auto item = c.receive(wait)) {
            handle(c, *item, index, counters);
        } else if (c.closed()) {
            counters.fail("server closed: " + c.closeReason());
            return;
        }
    }
}

void runHeavy(const Endpoint& ep, const HeavyOptions& o, int index, const std::atomic<bool>& stop,
              std::chrono::seconds limit, HeavyCounters& counters) {
    const auto end = Clock::now() + limit;
    client::Client c;
    if (auto connected = c.connect(ep.host, ep.port, ep.path); !connected) {
        counters.fail("connect: " + connected.error());
        return;
    }
    if (auto welcome = c.handshake(); !welcome) {
        counters.fail("handshake: " + welcome.error().message);
        return;
    }
    const double extent = openDataset(c, o, stop, counters);
    if (extent < 0.0) return;
    configure(c, o);
    turnAndRead(c, o, index, extent, stop, end, counters);
    c.send(p::ClientBye{0, "bench neighbour done"});
    c.close();
}

}  // namespace

void runHeavyClient(const Endpoint& ep, const HeavyOptions& o, int index,
                    const std::atomic<bool>& stop, std::chrono::seconds limit,
                    HeavyCounters& counters) noexcept {
    try {
        runHeavy(ep, o, index, stop, limit, counters);
    } catch (const std::exception& e) {
        counters.fail(std::string("exception: ") + e.what());
    } catch (...) {
        counters.fail("unknown exception");
    }
    counters.ended = true;
}

HeavyClients::HeavyClients(const Endpoint& ep, const HeavyOptions& o, int count,
                           std::chrono::seconds limit) {
    try {
        for (int i = 0; i < count; ++i) {
            mCounters.push_back(std::make_unique<HeavyCounters>());
            mThreads.emplace_back(runHeavyClient, ep, o, i, std::cref(mStop), limit,
                                  std::ref(*mCounters.back()));
        }
    } catch (...) {
        stop();  // the threads already started must not outlive us
        throw;
    }
}

HeavyClients::~HeavyClients() {
    stop();
}

int HeavyClients::waitLoaded(std::chrono::seconds timeout) const {
    const auto deadline = Clock::now() + timeout;
    while (true) {
        int loaded = 0;
        bool settled = true;
        for (const auto& c : mCounters) {
            const bool hadFrame = c->frames > 0;
            loaded += hadFrame;
            settled = settled && (hadFrame || c->ended);
        }
        if (settled || Clock::now() >= deadline) return loaded;
        std::this_thread::sleep_for(50ms);
    }
}

std::vector<std::uint64_t> HeavyClients::frames() const {
    std::vector<std::uint64_t> n;
    for (const auto& c : mCounters) n.push_back(c->frames);
    return n;
}

void HeavyClients::stop() {
    mStop = true;
    for (auto& t : mThreads)
        if (t.joinable()) t.join();
}

}  // namespace obscura::cli
