#pragma once
// One session's link, estimated from what the server already sees: the size
// and hand-over time of each frame it sends, and when the client acks it
// (frame_ack, PROTOCOL.md "Flow control"). Delivery-rate samples follow
// BBR's (Cardwell et al. 2016, "BBR: Congestion-Based Congestion
// Control"): bytes acked between a frame's send and its ack, over the time
// that took (the longer of the acks' and the sends' spans, as BBR's
// delivery-rate estimation has it), kept as a windowed maximum because a sample can only
// underestimate (the server was idle, or the client was slow to ack). The
// round-trip time is a frame's ack delay (smoothed), and its propagation
// part the windowed minimum of the ack delays and of the connection's
// ping round trips (a ping carries no frame, so it sees the bare path when
// the link is idle). A frame's ack delay less that minimum is its transit,
// which gives a second rate sample: when one frame at a time crosses the
// link (a closed loop), bytes acked per interval never see a full pipe.
// That sample is taken only for a frame sent alone (no wait behind
// another) while pings keep the minimum honest (an ack delay always holds
// some transit of its own), and the median of the last TRANSIT_SAMPLES is
// used: a link's burst allowance and the socket buffers make single
// transits short, which a maximum would keep. The estimate is the larger
// of the two.
// A client may say how long it held a frame before acking it (frame_ack
// held_ms: decode, display, its own queue). That time is taken out of the
// ack delay before any sample is made: the frame reached the client that
// much earlier, and a busy client would otherwise look like a slow link.
// Acks are cumulative, as the scheduler's window is. Not thread-safe: the render
// service calls it under its lock.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace obscura {

class LinkEstimator {
  public:
    using Clock = std::chrono::steady_clock;

    // One acked frame: how long from its hand-over to its arrival at the
    // client (the ack delay less the client's held time), how much it spent
    // on the server before (input to hand-over, 0 when no input was waiting
    // for it), and how long the client then held it.
    struct AckSample {
        Clock::time_point sentAt{};
        Clock::duration ackDelay{};
        Clock::duration serverLatency{};
        std::size_t bytes = 0;
        bool interactive = false;
        Clock::duration clientHeld{};
    };

    struct Estimates {
        double rttMinMs = 0.0;               // lowest ack delay or ping of the last RTT_WINDOW
        double rttSmoothedMs = 0.0;          // EWMA of the ack delay (RFC 6298's 1/8)
        double deliveryBitsPerSecond = 0.0;  // windowed maximum of the samples
        std::uint64_t samples = 0;           // acked frames so far
        double clientHeldMs = 0.0;           // EWMA of the acks' held time
    };

    static constexpr std::size_t MAX_IN_FLIGHT = 64;  // frames remembered unacked
    static constexpr auto RTT_WINDOW = std::chrono::seconds(10);
    static constexpr auto RATE_WINDOW = std::chrono::seconds(2);
    static constexpr std::size_t TRANSIT_SAMPLES = 15;

    void onSent(std::uint32_t frameId, std::size_t bytes, Clock::time_point at,
                Clock::duration serverLatency, bool interactive);
    // The newest frame the ack covers, or nothing when it covers no frame
    // this estimator remembers. `held`: how long the client says it held
    // that frame before acking (at most the ack delay counts).
    std::optional<AckSample> onAck(std::uint32_t frameId, Clock::time_point at,
                                   Clock::duration held = Clock::duration::zero());
    // A ping's round trip on the same connection.
    void onRoundTrip(Clock::duration rtt, Clock::time_point at);

    Estimates estimates() const { return mEstimates; }

  private:
    struct Sent {
        std::uint32_t frameId = 0;
        std::size_t bytes = 0;
        Clock::time_point sentAt{};
        Clock::duration serverLatency{};
        bool interactive = false;
        bool alone = false;  // nothing else was in flight when it left
        // The acked total and its time when this frame left: its delivery
        // sample spans from there to its own ack.
        std::uint64_t deliveredAtSend = 0;
        Clock::time_point deliveredTimeAtSend{};
        // When the newest frame acked by then had left (BBR's first_sent_time).
        Clock::time_point firstSentAtSend{};
    };
    struct Timed {
        Clock::time_point at{};
        double value = 0.0;
    };

    void addMinimum(Clock::time_point at, double ms);
    void addDeliverySample(const Sent& frame, Clock::time_point ackedAt);
    void addRate(Clock::time_point at, double bitsPerSecond);
    void addTransitRate(double bitsPerSecond);
    double transitMedian() const;

    std::deque<Sent> mInFlight;
    std::uint64_t mDelivered = 0;  // bytes acked in all
    Clock::time_point mDeliveredTime{};
    Clock::time_point mFirstSentTime{};  // when the newest acked frame left
    std::optional<Clock::time_point> mLastPing;
    std::deque<Timed> mRtts;           // ascending values from front (monotone deque: min)
    std::deque<Timed> mRates;          // descending values from front (monotone deque: max)
    std::deque<double> mTransitRates;  // the newest TRANSIT_SAMPLES transit samples
    Estimates mEstimates;
};

}  // namespace obscura
