#pragma once
// The slice views of one session (PROTOCOL.md 4.3, docs/mpr.md): their
// geometry in patient space, and the per-view streaming state (frame ids,
// window, latest-wins). Plain data on the session's strand: no threads, no
// sockets; the session hands render jobs to a worker and reports back.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/DecodeError.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/ServerMessages.h"
#include "obscura/render/SliceRenderer.h"
#include "obscura/volume/VolumeGeometry.h"

namespace obscura {

struct SliceViewLimits {
    std::uint32_t maxViews = 8;
    std::uint32_t maxFramesInFlight = 2;  // per view
    SliceLimits slice;                    // pixels per side, slab samples, samples in all
};

struct SliceView {
    std::string name;
    std::uint16_t id = 0;  // frames' view_id, 1..
    protocol::SliceKind kind = protocol::SliceKind::Axial;
    SliceRequest request;  // plane, slab, window/level, interpolation
    int slabSamples = 1;
    bool link = true;
    // Streaming: `version` counts changes; one render at a time per view
    // renders the newest version (latest wins); `unacked` holds the frame
    // ids sent and not acknowledged (at most maxFramesInFlight).
    std::uint64_t version = 1;
    std::uint64_t renderedVersion = 0;
    std::uint32_t inputSeq = 0;  // the seq the newest version answers
    bool rendering = false;
    std::uint32_t nextFrameId = 1;
    std::uint32_t highestSent = 0;
    std::deque<std::uint32_t> unacked;
};

// What a worker needs to render one frame of a view.
struct SliceJob {
    std::uint16_t viewId = 0;
    std::uint32_t frameId = 0;
    std::uint32_t inputSeq = 0;
    SliceRequest request;
};

class SliceViewSet {
  public:
    explicit SliceViewSet(SliceViewLimits limits = {}) : mLimits(limits) {}

    // Creates or changes a view (absent geometry keeps the current value);
    // checks the plane and the work against the limits before anything is
    // rendered. `volume` is the session's dataset.
    protocol::Expected<SliceView*> apply(const protocol::SetView& m, const Volume& volume);
    bool remove(const std::string& name);
    void clear() { mViews.clear(); }

    SliceView* find(const std::string& name);
    SliceView* findById(std::uint16_t id);
    const std::vector<SliceView>& views() const { return mViews; }

    // Moves every other linked view through `point` (patient mm); returns
    // the names of the views that moved.
    std::vector<std::string> linkThrough(const std::string& picked, glm::dvec3 point,
                                         std::uint32_t seq);

    // The overlay data of a view: labels, cube, pixel mapping, reference lines.
    protocol::ViewStateMessage stateOf(const SliceView& view, std::uint32_t seq) const;

    // The next frame to render: views with a newer version, not rendering
    // and with room in their window. Marks the view rendering.
    std::optional<SliceJob> nextJob();
    // A job's frame was queued for the client (sent) or was not (failed or
    // dropped before queueing).
    void finished(std::uint16_t viewId, std::uint32_t frameId, bool sent);
    // frame_ack for a slice view: false when that frame was never sent.
    bool acknowledge(std::uint16_t viewId, std::uint32_t frameId);
    // A sent frame that will never reach the client frees its slot.
    void release(std::uint16_t viewId, std::uint32_t frameId);

  private:
    std::uint16_t freeId();

    SliceViewLimits mLimits;
    std::vector<SliceView> mViews;  // at most maxViews: a vector is simplest
    std::uint16_t mNextId = 1;
};

}  // namespace obscura
