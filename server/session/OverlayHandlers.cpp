// Overlays of the 3D view (docs/mpr.md section 10): set_overlays turns the
// slice-plane outlines on or off; while on, every change of the slice
// views (set_view, remove_view, a linked pick: all end in sendViewStates)
// recomputes them, and a change is a new state for the render service.
#include "obscura/render/PlaneOutline.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace {

// The web client's reference-line colours (client/web/js/sliceViews.js),
// so a plane in the 3D view and the lines in the panes match.
glm::vec3 colourOf(protocol::SliceKind kind) {
    switch (kind) {
        case protocol::SliceKind::Axial:
            return {0xf5 / 255.0f, 0xc5 / 255.0f, 0x42 / 255.0f};
        case protocol::SliceKind::Coronal:
            return {0x4e / 255.0f, 0xc9 / 255.0f, 0xf5 / 255.0f};
        case protocol::SliceKind::Sagittal:
            return {0xf5 / 255.0f, 0x5f / 255.0f, 0x9b / 255.0f};
        case protocol::SliceKind::Oblique:
            break;
    }
    return {0x88 / 255.0f, 0xff / 255.0f, 0x88 / 255.0f};
}

bool sameOutlines(const std::vector<PlaneOutline>& a, const std::vector<PlaneOutline>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].polygon != b[i].polygon || a[i].colour != b[i].colour) return false;
    return true;
}

}  // namespace

void Session::on(std::uint32_t seq, const protocol::SetOverlays& m) {
    mSlicePlanes = m.slicePlanes;
    refreshPlaneOutlines(seq);
}

void Session::refreshPlaneOutlines(std::uint32_t seq) {
    std::vector<PlaneOutline> outlines;
    if (mSlicePlanes && mHasDataset && mState.volume) {
        auto volume = VolumeGeometry::of(*mState.volume);
        // A volume without usable geometry has no slice views either.
        if (volume) {
            for (const SliceView& view : mSliceViews.views()) {
                auto slice =
                    SliceGeometry::of(view.request.plane, sliceViewLimits().slice.maxSidePx);
                if (!slice) continue;
                PlaneOutline outline{planeOutlineInVolume(*volume, *slice), colourOf(view.kind)};
                if (outline.polygon.size() >= 3) outlines.push_back(std::move(outline));
            }
        }
    }
    if (sameOutlines(outlines, mState.planeOutlines)) return;
    mState.planeOutlines = std::move(outlines);
    submitState(seq);
}

}  // namespace obscura
