// measure -> measurement (PROTOCOL.md "measure", docs/mpr.md section 6):
// distances, angles and values at once on the strand (microseconds), region
// statistics on the blocking pool, one at a time per session (a region may
// visit up to 67 M voxels).
#include <algorithm>
#include <cmath>

#include <boost/asio/post.hpp>

#include "obscura/protocol/ViewFields.h"
#include "obscura/render/Measurement.h"
#include "obscura/render/RegionStatistics.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

glm::dvec3 toGlm(const protocol::Vec3& v) {
    return {v[0], v[1], v[2]};
}

Region regionFrom(const protocol::MeasureRegion& r) {
    if (r.shape == protocol::RegionShape::Sphere) return SphereRegion{toGlm(r.center), r.radius};
    BoxRegion box{toGlm(r.center), toGlm(r.halfSize), glm::dmat3(1.0)};
    if (r.axes)
        for (int i = 0; i < 3; ++i) box.axes[i] = toGlm((*r.axes)[static_cast<std::size_t>(i)]);
    return box;
}

void putStats(protocol::Measurement& out, const RegionStats& s) {
    out.count = s.count;
    out.nonFinite = s.nonFinite;
    out.volumeMm3 = s.volumeMm3;
    if (s.count == 0) return;  // no moments: NaN is not JSON
    out.mean = s.mean;
    out.min = s.min;
    out.max = s.max;
    out.stddev = s.stddev;
}

// The sphere of a centre and a rim point: the radius is their distance.
Result<protocol::MeasureRegion> sphereFromPoints(const glm::dvec3& centre, const glm::dvec3& rim) {
    const double radius = glm::length(rim - centre);
    if (!(radius > 0.0)) return makeError("the rim point is the centre");
    if (radius > protocol::MAX_REGION_MM) return makeError("the sphere is too large");
    protocol::MeasureRegion region;
    region.shape = protocol::RegionShape::Sphere;
    region.center = {centre.x, centre.y, centre.z};
    region.radius = radius;
    return region;
}

// The box of two opposite corners clicked on one slice view: its edges run
// along the image's right, up and normal, it spans the corners in the plane
// and `depth` mm along the normal, centred on the plane.
protocol::MeasureRegion boxOnView(const SliceGeometry& view, const glm::dvec3& a,
                                  const glm::dvec3& b, double depth) {
    const glm::dvec3 d = b - a;
    const glm::dvec3 centre = 0.5 * (a + b);
    protocol::MeasureRegion region;
    region.shape = protocol::RegionShape::Box;
    region.center = {centre.x, centre.y, centre.z};
    region.halfSize = {0.5 * std::abs(glm::dot(d, view.right())),
                       0.5 * std::abs(glm::dot(d, view.up())), 0.5 * depth};
    const auto vec = [](const glm::dvec3& v) { return protocol::Vec3{v.x, v.y, v.z}; };
    region.axes =
        std::array<protocol::Vec3, 3>{vec(view.right()), vec(view.up()), vec(view.normal())};
    return region;
}

// A region given by two points (PROTOCOL.md "measure") in its centre and
// size form. Box corners must be pixels of one slice view, whose axes the
// box takes.
Result<protocol::MeasureRegion> regionFromPoints(const protocol::Measure& m,
                                                 const std::vector<glm::dvec3>& points,
                                                 SliceViewSet& views, int maxSidePx,
                                                 const glm::dvec3& spacing) {
    if (m.region->shape == protocol::RegionShape::Sphere)
        return sphereFromPoints(points[0], points[1]);
    const auto* a = std::get_if<protocol::ViewPixel>(&m.points[0]);
    const auto* b = std::get_if<protocol::ViewPixel>(&m.points[1]);
    if (!a || !b || a->view != b->view)
        return makeError("a box takes two pixels of one slice view");
    const SliceView* view = views.find(a->view);
    if (!view) return makeError("no slice view '" + a->view + "'");
    auto slice = SliceGeometry::of(view->request.plane, maxSidePx);
    if (!slice) return makeError(slice.message());
    // Default depth: the slab the view shows, else one voxel (the coarsest
    // spacing) so that a thin slice still holds a layer of voxel centres.
    const double depth = m.region->depthMm.value_or(
        view->request.slabMm > 0.0 ? view->request.slabMm
                                   : std::max({spacing.x, spacing.y, spacing.z}));
    protocol::MeasureRegion region = boxOnView(*slice, points[0], points[1], depth);
    if (std::max(region.halfSize[0], region.halfSize[1]) > protocol::MAX_REGION_MM)
        return makeError("the box is too large");
    return region;
}

}  // namespace

// Pixel points of slice views become patient points; false: refused (sent).
bool Session::resolveMeasurePoints(const protocol::Measure& m, std::vector<glm::dvec3>& points) {
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        const std::string field = "points[" + std::to_string(i) + "]";
        if (const auto* p = std::get_if<protocol::Vec3>(&m.points[i])) {
            points.push_back(toGlm(*p));
            continue;
        }
        const auto& pixel = std::get<protocol::ViewPixel>(m.points[i]);
        const SliceView* view = mSliceViews.find(pixel.view);
        if (!view) {
            sendError(m.seq, ErrorCode::NotFound, "no slice view '" + pixel.view + "'",
                      field + ".view");
            return false;
        }
        const glm::ivec2 size = view->request.plane.sizePx;
        if (pixel.x > size.x || pixel.y > size.y) {
            sendError(m.seq, ErrorCode::OutOfRange, "the pixel is outside the view", field);
            return false;
        }
        auto slice = SliceGeometry::of(view->request.plane, sliceViewLimits().slice.maxSidePx);
        if (!slice) {
            sendError(m.seq, ErrorCode::Internal, slice.message(), field);
            return false;
        }
        points.push_back(slice->patientAt({pixel.x, pixel.y}));
    }
    return true;
}

void Session::on(std::uint32_t seq, const protocol::Measure& m) {
    if (!mHasDataset) return sendError(seq, ErrorCode::BadState, "no dataset open");
    std::vector<glm::dvec3> points;
    if (!resolveMeasurePoints(m, points)) return;
    protocol::Measurement out;
    out.seq = seq;
    out.id = m.id;
    out.kind = m.kind;
    for (const glm::dvec3& p : points) out.points.push_back({p.x, p.y, p.z});
    // Values are HU when a CT's loader applied its rescale (docs/mpr.md 1).
    out.unit = mState.volume->modality == "CT" ? "HU" : "";
    switch (m.kind) {
        case protocol::MeasureKind::Distance: {
            auto d = distanceMm(points[0], points[1]);
            if (!d) return sendError(seq, ErrorCode::BadValue, d.message(), "points");
            out.distanceMm = *d;
            return sendMessage(out);
        }
        case protocol::MeasureKind::Angle: {
            auto a = angleDegrees(points[0], points[1], points[2]);
            if (!a) return sendError(seq, ErrorCode::BadValue, a.message(), "points");
            out.angleDegrees = *a;
            return sendMessage(out);
        }
        case protocol::MeasureKind::Value: {
            const Interpolation interpolation = m.interpolation == protocol::Interpolation::Nearest
                                                    ? Interpolation::Nearest
                                                    : Interpolation::Trilinear;
            auto v = valueAt(*mState.volume, points[0], interpolation);
            if (!v) return sendError(seq, ErrorCode::OutOfRange, v.message(), "points[0]");
            out.value = v->value;
            out.voxel = std::array<std::uint32_t, 3>{static_cast<std::uint32_t>(v->voxel.x),
                                                     static_cast<std::uint32_t>(v->voxel.y),
                                                     static_cast<std::uint32_t>(v->voxel.z)};
            out.index = protocol::Vec3{v->index.x, v->index.y, v->index.z};
            return sendMessage(out);
        }
        case protocol::MeasureKind::Region: {
            if (!m.region->fromPoints) return measureRegion(seq, m, std::move(out));
            auto region = regionFromPoints(
                m, points, mSliceViews, sliceViewLimits().slice.maxSidePx, mState.volume->spacing);
            if (!region) return sendError(seq, ErrorCode::BadValue, region.message(), "points");
            protocol::Measure resolved = m;
            resolved.region = *region;
            return measureRegion(seq, resolved, std::move(out));
        }
    }
}

void Session::measureRegion(std::uint32_t seq, const protocol::Measure& m,
                            protocol::Measurement out) {
    if (mMeasuring) return sendError(seq, ErrorCode::BadState, "a region measurement is running");
    mMeasuring = true;
    net::post(mContext.blockingPool, [self = shared_from_this(), seq, volume = mState.volume,
                                      region = regionFrom(*m.region),
                                      out = std::move(out)]() mutable {
        // No exception may leave a pool thread: it becomes this request's error.
        Result<RegionStats> stats = makeError("not measured");
        try {
            stats = regionStatistics(*volume, region);
        } catch (const std::exception& e) {
            stats = makeError(std::string("region statistics failed: ") + e.what());
        }
        if (stats) putStats(out, *stats);
        net::post(self->mExecutor, [self, seq, out = std::move(out), stats = std::move(stats)] {
            self->mMeasuring = false;
            if (self->closing()) return;
            if (!stats) {
                const bool tooLarge =
                    stats.message().find("voxels, more than") != std::string::npos;
                return self->sendError(seq, tooLarge ? ErrorCode::TooLarge : ErrorCode::BadValue,
                                       stats.message(), "region");
            }
            self->sendMessage(out);
        });
    });
}

}  // namespace obscura
