// The slice views of a session (PROTOCOL.md 4.3, docs/mpr.md): set_view,
// remove_view, picks on a slice view and their frames. Slices are rendered
// on the CPU on the blocking pool, never on the GL render thread; each view
// renders one frame at a time (latest wins) within its own window, and a
// session runs at most MAX_SLICE_RENDERS of them at once, so a client cannot
// queue unbounded work.
#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>

#include "obscura/render/LinkedViews.h"
#include "obscura/render/Measurement.h"
#include "obscura/session/Session.h"
#include "obscura/session/SliceFrame.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

constexpr std::uint32_t MAX_SLICE_RENDERS = 2;

}  // namespace

SliceViewLimits Session::sliceViewLimits() const {
    SliceViewLimits limits;
    limits.maxViews = mContext.limits.maxViews;
    limits.maxFramesInFlight = std::max<std::uint32_t>(1, mContext.limits.maxFramesInFlight);
    limits.slice.maxSidePx = static_cast<int>(mContext.service.maxSliceSidePx);
    limits.slice.maxSlabSamples = static_cast<int>(mContext.service.maxSlabSamples);
    limits.slice.maxSamples = mContext.service.maxSliceSamples;
    return limits;
}

bool Session::refuseWithoutViews(std::uint32_t seq) {
    if (!mViewsEnabled) {
        sendError(seq, ErrorCode::BadState,
                  "slice views need the \"views\" capability in hello.capabilities");
        return true;
    }
    if (!mHasDataset) {
        sendError(seq, ErrorCode::BadState, "no dataset open");
        return true;
    }
    return false;
}

void Session::on(std::uint32_t seq, const protocol::SetView& m) {
    if (refuseWithoutViews(seq)) return;
    auto view = mSliceViews.apply(m, *mState.volume);
    if (!view) return sendError(seq, view.error().code, view.error().message, view.error().field);
    // Every view's reference lines may have changed: all states go out,
    // this one first.
    sendViewStates(seq, m.view);
    pumpSliceViews();
}

void Session::on(std::uint32_t seq, const protocol::RemoveView& m) {
    if (refuseWithoutViews(seq)) return;
    if (!mSliceViews.remove(m.view))
        return sendError(seq, ErrorCode::NotFound, "no slice view '" + m.view + "'", "view");
    sendMessage(protocol::ViewRemoved{seq, m.view});
    sendViewStates(seq, "");
}

void Session::sendViewStates(std::uint32_t seq, const std::string& first) {
    if (const SliceView* v = mSliceViews.find(first)) sendMessage(mSliceViews.stateOf(*v, seq));
    for (const SliceView& v : mSliceViews.views())
        if (v.name != first) sendMessage(mSliceViews.stateOf(v, seq));
    refreshPlaneOutlines(seq);  // the 3D view's outlines follow the views
}

void Session::dropSliceViews(std::uint32_t seq) {
    for (const SliceView& v : mSliceViews.views()) sendMessage(protocol::ViewRemoved{seq, v.name});
    mSliceViews.clear();
    mState.planeOutlines.clear();  // the caller submits the new dataset's state
}

void Session::pickOnView(const protocol::Pick& m) {
    if (refuseWithoutViews(m.seq)) return;
    const SliceView* view = mSliceViews.find(m.view);
    if (!view)
        return sendError(m.seq, ErrorCode::NotFound, "no slice view '" + m.view + "'", "view");
    const glm::ivec2 size = view->request.plane.sizePx;
    if (m.x >= static_cast<std::uint32_t>(size.x))
        return sendError(m.seq, ErrorCode::OutOfRange, "x must be below the view's width", "x");
    if (m.y >= static_cast<std::uint32_t>(size.y))
        return sendError(m.seq, ErrorCode::OutOfRange, "y must be below the view's height", "y");
    auto slice = SliceGeometry::of(view->request.plane, sliceViewLimits().slice.maxSidePx);
    if (!slice) return sendError(m.seq, ErrorCode::Internal, slice.message());
    // The pixel's centre, on the plane (a slab's middle).
    const glm::dvec3 point = pickPoint(*slice, {m.x + 0.5, m.y + 0.5});
    const auto value = valueAt(*mState.volume, point, Interpolation::Trilinear);
    protocol::PickResult result;
    result.seq = m.seq;
    result.view = m.view;
    result.hit = static_cast<bool>(value);
    if (value) {
        result.position = {point.x, point.y, point.z};
        result.voxel = {static_cast<std::uint32_t>(value->voxel.x),
                        static_cast<std::uint32_t>(value->voxel.y),
                        static_cast<std::uint32_t>(value->voxel.z)};
        result.value = value->value;
    }
    sendMessage(result);
    // A point outside the volume would move the other slices off it.
    if (!value) return;
    if (mSliceViews.linkThrough(m.view, point, m.seq).empty()) return;
    sendViewStates(m.seq, m.view);
    pumpSliceViews();
}

void Session::ackSliceFrame(std::uint32_t seq, std::uint32_t viewId, std::uint32_t frameId) {
    if (viewId > 0xFFFF || !mSliceViews.acknowledge(static_cast<std::uint16_t>(viewId), frameId))
        return sendError(seq, ErrorCode::BadValue, "frame_id was never sent for that view_id",
                         "frame_id");
    pumpSliceViews();
}

void Session::pumpSliceViews() {
    if (closing() || !mState.volume) return;
    const SliceLimits limits = sliceViewLimits().slice;
    const protocol::Encoding encoding = mState.quality.encoding;
    const int jpegQuality = static_cast<int>(mState.quality.jpegQuality);
    while (mSliceRendersRunning < MAX_SLICE_RENDERS) {
        auto job = mSliceViews.nextJob();
        if (!job) return;
        ++mSliceRendersRunning;
        net::post(mContext.blockingPool,
                  [weak = weak_from_this(), volume = mState.volume, job = *job, encoding,
                   jpegQuality, limits, executor = mExecutor] {
                      // No exception may leave a pool thread: it becomes the job's error.
                      Result<FrameBytes> bytes = makeError("not rendered");
                      try {
                          bytes = renderSliceFrame(*volume, job, encoding, jpegQuality, limits);
                      } catch (const std::exception& e) {
                          bytes = makeError(std::string("slice render failed: ") + e.what());
                      }
                      net::post(executor, [weak, job, bytes = std::move(bytes)]() mutable {
                          if (auto self = weak.lock()) self->sliceFrameDone(job, std::move(bytes));
                      });
                  });
    }
}

void Session::sliceFrameDone(const SliceJob& job, Result<FrameBytes> bytes) {
    --mSliceRendersRunning;
    // A view removed (or a dataset replaced) while rendering: the frame is stale.
    const bool live = mSliceViews.findById(job.viewId) != nullptr;
    const bool send = live && bytes && !closing();
    if (live && !bytes) {
        spdlog::warn("session {}: slice view {}: {}", mSessionId, job.viewId, bytes.message());
        sendError(job.inputSeq, ErrorCode::Internal, "the slice view could not be rendered");
    }
    mSliceViews.finished(job.viewId, job.frameId, send);
    if (send) sendFrame(job.frameId, *bytes, static_cast<std::uint16_t>(job.viewId));
    pumpSliceViews();
}

}  // namespace obscura
