// Annotated screenshots (docs/mpr.md section 11): screenshot {annotate}
// is answered by the usual screenshot frame (PNG, checksum: the lossless
// still, untouched) and then by a copy with burned-in annotations: same
// frame id, flags final | screenshot | annotated, PNG, no checksum. The
// copy is made from the screenshot's own bytes on the blocking pool (PNG
// decoded, annotated, encoded again), so nothing on the render thread or
// in the scheduler changes and the still's pixels cannot be touched.
#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>

#include "obscura/encode/FrameEncoder.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace net = boost::asio;

namespace {

Result<FrameBytes> annotatedCopy(const std::vector<std::uint8_t>& screenshot,
                                 const ScreenshotAnnotations& annotations,
                                 const protocol::Limits& limits) {
    auto frame = protocol::decodeFrame(screenshot, limits);
    if (!frame) return makeError("annotate: " + frame.error().message);
    const protocol::FrameHeader& h = frame->header;
    const int width = static_cast<int>(h.width), height = static_cast<int>(h.height);
    auto pixels = decodePng(frame->payload, width, height);
    if (!pixels) return pixels.error();
    const AnnotatedImage annotated = drawAnnotations(*pixels, width, height, annotations);
    auto png = encodePng(annotated.rgba, width, height);
    if (!png) return png.error();
    protocol::FrameHeader copy = h;
    copy.flags = protocol::FRAME_FINAL | protocol::FRAME_SCREENSHOT | protocol::FRAME_ANNOTATED;
    copy.checksum = 0;
    return std::make_shared<const std::vector<std::uint8_t>>(protocol::encodeFrame(copy, *png));
}

}  // namespace

void Session::armAnnotation(std::uint32_t seq) {
    // The state the screenshot was asked for; only what the rendering is
    // (orientation, scale, method, preset), never the dataset's name.
    Scene scene;
    scene.volume = mState.volume;
    scene.camera = mState.camera;
    scene.method = mState.method;
    scene.transferFunction = mState.transferFunction;
    scene.viewport = mState.viewport;
    mPendingAnnotation = PendingAnnotation{seq, annotationsFor(scene)};
}

void Session::annotateScreenshot(const FrameBytes& bytes) {
    auto header = protocol::decodeFrameHeader(*bytes, mContext.limits);
    if (!header || !(header->flags & protocol::FRAME_SCREENSHOT) ||
        header->inputSeq != mPendingAnnotation->seq)
        return;
    const std::uint32_t frameId = header->frameId;
    const std::uint32_t seq = mPendingAnnotation->seq;
    net::post(
        mContext.blockingPool,
        [weak = weak_from_this(), bytes, annotations = std::move(mPendingAnnotation->annotations),
         limits = mContext.limits, executor = mExecutor, frameId, seq] {
            // No exception may leave a pool thread.
            Result<FrameBytes> copy = makeError("annotate: not made");
            try {
                copy = annotatedCopy(*bytes, annotations, limits);
            } catch (const std::exception& e) {
                copy = makeError(std::string("annotate: ") + e.what());
            }
            net::post(executor, [weak, frameId, seq, copy = std::move(copy)] {
                auto self = weak.lock();
                if (!self) return;
                if (!copy) {
                    spdlog::warn("session {}: {}", self->mSessionId, copy.message());
                    return self->sendError(seq, protocol::ErrorCode::Internal,
                                           "the annotated screenshot could not be made");
                }
                auto connection = self->mConnection.lock();
                if (connection && !self->closing())
                    connection->sendFrame(ANNOTATED_COPY_SLOT | frameId, *copy);
            });
        });
    mPendingAnnotation.reset();
}

}  // namespace obscura
