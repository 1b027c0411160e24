#pragma once
// What one session's interactive frames cost the link, chosen to keep its
// input-to-frame latency under a target (config `target_latency_ms`). A
// ladder of levels, each about 0.7 times the bytes of the one above: lower
// JPEG quality first, then a smaller interactive scale, with the video
// bitrate cap lowered in step. The client's own set_quality is the ceiling:
// level 0 is exactly what it asked for, and adaptation never raises it.
// Lossless interactive frames (raw, PNG) are never adapted: a client that
// asks for them wants those exact pixels.
//
// Driven by each acked interactive frame's estimated latency (its time on
// the server, plus its ack delay less half the minimum round trip, which is
// the ack's own way back). Only the part the link adds is acted on: a
// frame that is slow because the render is slow is no reason to send fewer
// bytes. Steps down at once by as many levels as the transit needs, up one
// level at a time after a longer hold, so it does not oscillate. Frames
// sent before a change say nothing of the new level and are ignored. CPU only,
// not thread-safe (the render service calls it under its lock).
#include <chrono>
#include <cstdint>

#include "obscura/session/LinkEstimator.h"

namespace obscura {

struct LinkChoice {
    int level = 0;
    double scaleFactor = 1.0;         // on the client's interactive scale
    int jpegQualityCap = 100;         // the client's jpeg_quality, at most this
    double videoBitrateFactor = 1.0;  // on the encoder's bitrate cap
    bool operator==(const LinkChoice&) const = default;
};

class LinkAdaptation {
  public:
    using Clock = LinkEstimator::Clock;
    static constexpr int LEVELS = 8;

    // targetMs 0: adaptation off (level 0 always).
    explicit LinkAdaptation(double targetMs = 0.0) : mTargetMs(targetMs) {}

    // One acked frame; returns whether the choice changed.
    bool update(const LinkEstimator::AckSample& sample, const LinkEstimator::Estimates& link,
                Clock::time_point now);

    const LinkChoice& choice() const { return mChoice; }
    double targetMs() const { return mTargetMs; }
    double latencyEstimateMs() const { return mLatencyMs; }
    std::uint64_t changes() const { return mChanges; }

    static LinkChoice level(int index);

  private:
    void moveTo(int level, Clock::time_point now);

    double mTargetMs = 0.0;
    LinkChoice mChoice;
    double mLatencyMs = 0.0;  // EWMA of the estimated latency
    double mEndsMs = 0.0;     // EWMA of the parts spent on the server and held by the client
    int mFresh = 0;           // samples of frames sent since the last change
    Clock::time_point mChangedAt{};
    std::uint64_t mChanges = 0;
};

}  // namespace obscura
