#include "obscura/session/SliceViewSet.h"

#include <algorithm>
#include <cmath>

#include "obscura/render/LinkedViews.h"
#include "obscura/render/OrientationLabels.h"

namespace obscura {

namespace {

using protocol::ErrorCode;

protocol::DecodeError refusal(ErrorCode code, std::string field, std::string message) {
    return protocol::DecodeError{code, std::move(field), std::move(message), std::nullopt};
}

glm::dvec3 toGlm(const protocol::Vec3& v) {
    return {v[0], v[1], v[2]};
}

protocol::Vec3 toWire(glm::dvec3 v) {
    return {v.x, v.y, v.z};
}

ViewKind viewKind(protocol::SliceKind kind) {
    switch (kind) {
        case protocol::SliceKind::Coronal:
            return ViewKind::Coronal;
        case protocol::SliceKind::Sagittal:
            return ViewKind::Sagittal;
        case protocol::SliceKind::Oblique:
            return ViewKind::Oblique;
        default:
            return ViewKind::Axial;
    }
}

SlabMode slabMode(protocol::SlabMode mode) {
    switch (mode) {
        case protocol::SlabMode::Mip:
            return SlabMode::Mip;
        case protocol::SlabMode::MinIp:
            return SlabMode::MinIp;
        default:
            return SlabMode::Average;
    }
}

protocol::SlabMode wireSlabMode(SlabMode mode) {
    switch (mode) {
        case SlabMode::Mip:
            return protocol::SlabMode::Mip;
        case SlabMode::MinIp:
            return protocol::SlabMode::MinIp;
        default:
            return protocol::SlabMode::Average;
    }
}

// The geometry a set_view asks for, over the view's current one (or, for a
// new view, the kind's standard plane through the volume centre).
ViewPlane planeFor(const protocol::SetView& m, const SliceView* current,
                   const VolumeGeometry& geometry) {
    const glm::ivec2 size(static_cast<int>(m.width), static_cast<int>(m.height));
    const ViewKind kind = viewKind(m.kind);
    const bool sameKind = current && current->kind == m.kind;
    ViewPlane plane = standardPlane(geometry, kind, geometry.centre(), size);
    if (current) plane.center = current->request.plane.center;
    if (sameKind && kind == ViewKind::Oblique) {
        plane.normal = current->request.plane.normal;
        plane.up = current->request.plane.up;
    }
    // Kept: the height in mm; the width follows the new aspect (square pixels).
    double fovHeight = current ? current->request.plane.fovMm.y : plane.fovMm.y;
    if (m.center) plane.center = toGlm(*m.center);
    if (m.normal) plane.normal = toGlm(*m.normal);
    if (m.up) plane.up = toGlm(*m.up);
    if (m.fov) fovHeight = *m.fov;
    plane.fovMm = {fovHeight * size.x / size.y, fovHeight};
    plane.sizePx = size;
    return plane;
}

// Slab samples as renderSlice plans them (SliceRenderer.h), or 0 when over the limit.
int slabSamplesFor(double slabMm, double smallestSpacing, int maxSamples) {
    if (slabMm == 0.0) return 1;
    const double n = std::ceil(slabMm / smallestSpacing) + 1.0;
    return n <= maxSamples ? static_cast<int>(n) : 0;
}

}  // namespace

protocol::Expected<SliceView*> SliceViewSet::apply(const protocol::SetView& m,
                                                   const Volume& volume) {
    auto geometry = VolumeGeometry::of(volume);
    if (!geometry)
        return refusal(ErrorCode::BadState, "",
                       "the dataset has no usable geometry: " + geometry.message());
    SliceView* current = find(m.view);
    if (!current && mViews.size() >= mLimits.maxViews)
        return refusal(ErrorCode::TooLarge, "view",
                       "a session has at most max_views (" + std::to_string(mLimits.maxViews) +
                           ") slice views");
    const ViewPlane plane = planeFor(m, current, *geometry);
    if (auto slice = SliceGeometry::of(plane, mLimits.slice.maxSidePx); !slice)
        return refusal(m.width > static_cast<std::uint32_t>(mLimits.slice.maxSidePx) ||
                               m.height > static_cast<std::uint32_t>(mLimits.slice.maxSidePx)
                           ? ErrorCode::TooLarge
                           : ErrorCode::BadValue,
                       m.up ? "up" : "normal", slice.message());
    const int samples =
        slabSamplesFor(m.slabMm, geometry->smallestSpacing(), mLimits.slice.maxSlabSamples);
    if (samples == 0)
        return refusal(ErrorCode::TooLarge, "slab_mm",
                       "the slab needs more than " + std::to_string(mLimits.slice.maxSlabSamples) +
                           " samples at the volume's spacing");
    const std::uint64_t work =
        std::uint64_t{m.width} * m.height * static_cast<std::uint64_t>(samples);
    if (work > mLimits.slice.maxSamples)
        return refusal(
            ErrorCode::TooLarge, "width",
            "width x height x slab samples is over " + std::to_string(mLimits.slice.maxSamples));
    if (!current) {
        SliceView created;
        created.name = m.view;
        created.id = freeId();
        const ValueRange range = volume.valueRange();
        created.request.window = std::max(range.max - range.min, 1e-6);
        created.request.level = 0.5 * (range.max + range.min);
        mViews.push_back(std::move(created));
        current = &mViews.back();
    }
    SliceView& v = *current;
    v.kind = m.kind;
    v.request.plane = plane;
    v.request.slabMm = m.slabMm;
    v.request.slabMode = slabMode(m.slabMode);
    if (m.window) v.request.window = *m.window;
    if (m.level) v.request.level = *m.level;
    v.request.interpolation = m.interpolation == protocol::Interpolation::Nearest
                                  ? Interpolation::Nearest
                                  : Interpolation::Trilinear;
    v.slabSamples = samples;
    v.link = m.link;
    ++v.version;
    v.inputSeq = m.seq;
    return current;
}

bool SliceViewSet::remove(const std::string& name) {
    return std::erase_if(mViews, [&](const SliceView& v) { return v.name == name; }) > 0;
}

SliceView* SliceViewSet::find(const std::string& name) {
    for (SliceView& v : mViews)
        if (v.name == name) return &v;
    return nullptr;
}

SliceView* SliceViewSet::findById(std::uint16_t id) {
    for (SliceView& v : mViews)
        if (v.id == id) return &v;
    return nullptr;
}

std::uint16_t SliceViewSet::freeId() {
    // Ids go round, skipping live ones, so a render finishing for a removed
    // view never lands on a new one; at most maxViews are live.
    for (std::uint32_t tries = 0; tries < 0xFFFF; ++tries) {
        const std::uint16_t id = mNextId;
        mNextId = mNextId == 0xFFFF ? 1 : static_cast<std::uint16_t>(mNextId + 1);
        if (std::none_of(mViews.begin(), mViews.end(),
                         [&](const SliceView& v) { return v.id == id; }))
            return id;
    }
    return 0;  // unreachable: maxViews is far below 65535
}

std::vector<std::string> SliceViewSet::linkThrough(const std::string& picked, glm::dvec3 point,
                                                   std::uint32_t seq) {
    std::vector<std::string> moved;
    for (SliceView& v : mViews) {
        if (v.name == picked || !v.link) continue;
        v.request.plane = throughPoint(v.request.plane, point);
        ++v.version;
        v.inputSeq = seq;
        moved.push_back(v.name);
    }
    return moved;
}

protocol::ViewStateMessage SliceViewSet::stateOf(const SliceView& view, std::uint32_t seq) const {
    protocol::ViewStateMessage s;
    s.seq = seq;
    s.view = view.name;
    s.viewId = view.id;
    s.kind = view.kind;
    const ViewPlane& plane = view.request.plane;
    s.center = toWire(plane.center);
    s.fov = plane.fovMm.y;
    s.width = static_cast<std::uint32_t>(plane.sizePx.x);
    s.height = static_cast<std::uint32_t>(plane.sizePx.y);
    s.slabMm = view.request.slabMm;
    s.slabMode = wireSlabMode(view.request.slabMode);
    s.slabSamples = static_cast<std::uint32_t>(view.slabSamples);
    s.window = view.request.window;
    s.level = view.request.level;
    s.link = view.link;
    auto slice = SliceGeometry::of(plane, mLimits.slice.maxSidePx);
    if (!slice) return s;  // apply() checked it: cannot happen
    s.normal = toWire(slice->normal());
    s.up = toWire(slice->up());
    const EdgeLabels labels = edgeLabels(*slice);
    s.labels = {labels.left, labels.right, labels.top, labels.bottom};
    const glm::dmat3 cube = orientationCubeRotation(*slice);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) s.cube[static_cast<std::size_t>(r * 3 + c)] = cube[c][r];
    s.topLeft = toWire(slice->topLeft());
    s.stepX = toWire(slice->stepX());
    s.stepY = toWire(slice->stepY());
    for (const SliceView& other : mViews) {
        if (other.id == view.id) continue;
        auto otherSlice = SliceGeometry::of(other.request.plane, mLimits.slice.maxSidePx);
        if (!otherSlice) continue;
        if (auto line = referenceLine(*slice, *otherSlice))
            s.referenceLines.push_back(
                {other.name, {line->first.x, line->first.y}, {line->second.x, line->second.y}});
    }
    return s;
}

std::optional<SliceJob> SliceViewSet::nextJob() {
    for (SliceView& v : mViews) {
        if (v.rendering || v.renderedVersion >= v.version) continue;
        if (v.unacked.size() >= mLimits.maxFramesInFlight) continue;
        v.rendering = true;
        v.renderedVersion = v.version;
        return SliceJob{v.id, v.nextFrameId++, v.inputSeq, v.request};
    }
    return std::nullopt;
}

void SliceViewSet::finished(std::uint16_t viewId, std::uint32_t frameId, bool sent) {
    SliceView* v = findById(viewId);
    if (!v) return;  // removed while rendering
    v->rendering = false;
    if (!sent) return;
    v->unacked.push_back(frameId);
    v->highestSent = std::max(v->highestSent, frameId);
}

bool SliceViewSet::acknowledge(std::uint16_t viewId, std::uint32_t frameId) {
    SliceView* v = findById(viewId);
    if (!v || frameId == 0 || frameId > v->highestSent) return false;
    // An ack covers that frame and every earlier one (PROTOCOL.md Flow control).
    while (!v->unacked.empty() && v->unacked.front() <= frameId) v->unacked.pop_front();
    return true;
}

void SliceViewSet::release(std::uint16_t viewId, std::uint32_t frameId) {
    SliceView* v = findById(viewId);
    if (!v) return;
    std::erase(v->unacked, frameId);
}

}  // namespace obscura
