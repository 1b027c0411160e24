#include "obscura/session/LinkEstimator.h"

#include <algorithm>
#include <vector>

namespace obscura {

namespace {

double millis(LinkEstimator::Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

void LinkEstimator::onSent(std::uint32_t frameId, std::size_t bytes, Clock::time_point at,
                           Clock::duration serverLatency, bool interactive) {
    // Back from idle: the gap was the server's, not the link's, so the next
    // delivery sample starts now (BBR's restart from an application limit).
    const bool alone = mInFlight.empty();
    if (alone) {
        mDeliveredTime = at;
        mFirstSentTime = at;
    }
    if (mInFlight.size() >= MAX_IN_FLIGHT) mInFlight.pop_front();  // never acked
    mInFlight.push_back({frameId, bytes, at, serverLatency, interactive, alone, mDelivered,
                         mDeliveredTime, mFirstSentTime});
}

std::optional<LinkEstimator::AckSample> LinkEstimator::onAck(std::uint32_t frameId,
                                                             Clock::time_point ackedAt,
                                                             Clock::duration held) {
    std::optional<Sent> newest;
    while (!mInFlight.empty() && mInFlight.front().frameId <= frameId) {
        mDelivered += mInFlight.front().bytes;
        newest = mInFlight.front();
        mInFlight.pop_front();
    }
    if (!newest) return std::nullopt;
    // When the frame reached the client, as far as the client's word goes
    // (never before it was sent).
    const Clock::duration ackDelay = std::max(ackedAt - newest->sentAt, Clock::duration::zero());
    held = std::clamp(held, Clock::duration::zero(), ackDelay);
    const Clock::time_point at = ackedAt - held;
    mDeliveredTime = at;
    const Clock::duration delay = ackDelay - held;
    const double delayMs = millis(delay);
    const bool first = mEstimates.samples == 0;
    mEstimates.rttSmoothedMs =
        first ? delayMs : mEstimates.rttSmoothedMs + (delayMs - mEstimates.rttSmoothedMs) / 8.0;
    mEstimates.clientHeldMs =
        first ? millis(held)
              : mEstimates.clientHeldMs + (millis(held) - mEstimates.clientHeldMs) / 8.0;
    addMinimum(at, delayMs);
    addDeliverySample(*newest, at);
    mFirstSentTime = newest->sentAt;
    // The transit sample, only where the transit stands clear of the
    // minimum's own noise (a few ms of scheduling either side).
    const double transitMs = delayMs - mEstimates.rttMinMs;
    const bool pinged = mLastPing && *mLastPing >= at - RTT_WINDOW;
    if (newest->alone && pinged && transitMs >= 5.0 && transitMs >= 0.2 * delayMs)
        addTransitRate(static_cast<double>(newest->bytes) * 8.0 / (transitMs / 1000.0));
    mEstimates.deliveryBitsPerSecond =
        std::max(mRates.empty() ? 0.0 : mRates.front().value, transitMedian());
    ++mEstimates.samples;
    return AckSample{newest->sentAt,      delay, newest->serverLatency, newest->bytes,
                     newest->interactive, held};
}

void LinkEstimator::addDeliverySample(const Sent& frame, Clock::time_point ackedAt) {
    // BBR's interval (Cheng et al., "Delivery Rate Estimation", IETF draft):
    // the longer of the acks' span and the sends' span. An ack that came
    // late (a client stalled without saying so) starts the next frame's ack
    // span late, while the frames acked in it had crossed during the
    // stall; their sends, though, lie as far apart as they really left.
    const Clock::duration ackElapsed = ackedAt - frame.deliveredTimeAtSend;
    const Clock::duration sendElapsed = frame.sentAt - frame.firstSentAtSend;
    const double interval = millis(std::max(ackElapsed, sendElapsed)) / 1000.0;
    // Nothing is delivered in less than a round trip: a shorter interval is
    // compressed acks (Linux's tcp_rate.c drops such samples too).
    if (interval <= 0.0 || interval * 1000.0 < mEstimates.rttMinMs) return;
    const auto bytes = static_cast<double>(mDelivered - frame.deliveredAtSend);
    addRate(ackedAt, bytes * 8.0 / interval);
}

void LinkEstimator::onRoundTrip(Clock::duration rtt, Clock::time_point at) {
    mLastPing = at;
    addMinimum(at, std::max(0.0, millis(rtt)));
}

void LinkEstimator::addMinimum(Clock::time_point at, double ms) {
    // A monotone deque: the front is the minimum of the window.
    while (!mRtts.empty() && mRtts.back().value >= ms) mRtts.pop_back();
    mRtts.push_back({at, ms});
    while (mRtts.front().at < at - RTT_WINDOW) mRtts.pop_front();
    mEstimates.rttMinMs = mRtts.front().value;
}

void LinkEstimator::addRate(Clock::time_point at, double bitsPerSecond) {
    while (!mRates.empty() && mRates.back().value <= bitsPerSecond) mRates.pop_back();
    mRates.push_back({at, bitsPerSecond});
    while (mRates.front().at < at - RATE_WINDOW) mRates.pop_front();
}

void LinkEstimator::addTransitRate(double bitsPerSecond) {
    if (mTransitRates.size() >= TRANSIT_SAMPLES) mTransitRates.pop_front();
    mTransitRates.push_back(bitsPerSecond);
}

double LinkEstimator::transitMedian() const {
    if (mTransitRates.empty()) return 0.0;
    std::vector<double> sorted(mTransitRates.begin(), mTransitRates.end());
    const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), middle, sorted.end());
    return *middle;
}

}  // namespace obscura
