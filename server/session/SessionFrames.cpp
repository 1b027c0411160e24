// The session's side of the render service: its state goes in, frames and
// messages come back from other threads and are posted to the strand, and
// every frame that will never reach the client gives its window slot back.
// Also the blocking pool, where loading happens off the strand.
#include <algorithm>
#include <array>
#include <cmath>

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>
#include <glm/glm.hpp>

#include "obscura/render/Scene.h"
#include "obscura/render/TfPresetLibrary.h"
#include "obscura/session/Session.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

namespace {

float boundingRadius(const Volume& volume) {
    Scene scene;
    scene.volume = std::shared_ptr<const Volume>(&volume, [](const Volume*) {});
    return scene.boundingRadius();
}

// Where patient directions point in the 3D view's world frame (the client's
// orientation cube): world = volumeToWorld * local and patient = direction *
// local, so world = volumeToWorld * direction^-1 * patient. Made orthonormal
// (Gram-Schmidt) so a sheared header still gives a rotation.
std::array<double, 9> patientToWorld(const Volume& volume) {
    Scene scene;
    scene.volume = std::shared_ptr<const Volume>(&volume, [](const Volume*) {});
    const glm::dmat3 d = volume.direction;
    const bool invertible = std::abs(glm::determinant(d)) > 1e-12;
    glm::dmat3 m = glm::dmat3(scene.volumeToWorld()) * (invertible ? glm::inverse(d) : d);
    glm::dvec3 a = m[0], b = m[1], c = m[2];
    if (glm::length(a) < 1e-9) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
    a = glm::normalize(a);
    b -= glm::dot(b, a) * a;
    if (glm::length(b) < 1e-9) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
    b = glm::normalize(b);
    c = glm::cross(a, b) * (glm::dot(glm::cross(a, b), c) < 0.0 ? -1.0 : 1.0);
    m = glm::dmat3(a, b, c);
    std::array<double, 9> out{};
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            out[static_cast<std::size_t>(row * 3 + col)] = m[col][row];
    return out;
}

}  // namespace

void Session::runBlocking(std::uint32_t seq, std::function<void()> work) {
    net::post(mContext.blockingPool, [self = shared_from_this(), seq, work = std::move(work)] {
        // A pool thread must never see an exception (std::terminate would end
        // every session): it becomes this session's error.
        try {
            work();
        } catch (const std::exception& e) {
            spdlog::error("session {}: blocking work failed: {}", self->mSessionId, e.what());
            net::post(self->mExecutor, [self, seq] {
                self->sendError(seq, ErrorCode::Internal,
                                "the server could not finish this request (out of memory?)");
            });
        }
    });
}

void Session::showDataset(std::uint32_t seq, const LoadedDataset& loaded,
                          std::shared_ptr<const Volume> labels, std::uint64_t labelsId) {
    auto& s = mState;
    s.volume = loaded.volume;
    s.volumeId = loaded.volumeId;
    s.bricked = loaded.bricked;
    s.labels = std::move(labels);
    s.labelsId = labelsId;
    const std::string preset = defaultPresetFor(*s.volume);
    auto tf = TransferFunction::load(preset, s.volume->valueRange());
    if (tf) s.transferFunction = std::move(*tf);
    s.camera = Camera::orbit(30.0f, 20.0f, 2.6f, boundingRadius(*s.volume));
    mHasDataset = true;
    dropSliceViews(seq);
    sendMessage(protocol::DatasetOpened{seq, loaded.info, tf ? preset : std::string(),
                                        patientToWorld(*s.volume)});
    submitState(std::max(seq, mLastSeq));
}

void Session::submitState(std::uint32_t seq) {
    if (!mHasDataset) return;
    mContext.renderService.update(mClientId, mState, seq);
}

void Session::clientAck(std::uint32_t seq, const protocol::FrameAck& ack) {
    // An ack for a frame never sent would open the window for frames the
    // client has not read: flow control would be the client's to switch off.
    if (ack.frameId == 0 || ack.frameId > mHighestSentFrame)
        return sendError(seq, ErrorCode::BadValue, "frame_id was never sent", "frame_id");
    // The decoder bounds held_ms (0 .. MAX_HELD_MS); the estimator caps it
    // at the ack delay, so a lying client can only hide its own link.
    const auto held = std::chrono::microseconds(static_cast<std::int64_t>(ack.heldMs * 1000.0));
    mContext.renderService.acknowledge(mClientId, ack.frameId, held);
}

void Session::onRoundTrip(std::chrono::microseconds rtt) {
    mContext.renderService.noteRoundTrip(mClientId, rtt);
}

void Session::releaseFrame(std::uint32_t frameId, std::uint16_t viewId) {
    if (viewId != 0) return mSliceViews.release(viewId, frameId);
    mContext.renderService.release(mClientId, frameId);
}

void Session::sendFrame(std::uint32_t frameId, const FrameBytes& bytes, std::uint16_t viewId) {
    auto connection = mConnection.lock();
    if (!bytes || closing() || !connection) return releaseFrame(frameId, viewId);
    if (viewId == 0) mHighestSentFrame = std::max(mHighestSentFrame, frameId);
    // The slot names the window: the view in the high half, the frame in the low.
    connection->sendFrame(FrameSlot{viewId} << 32 | frameId, bytes);
    if (viewId == 0 && mPendingAnnotation) annotateScreenshot(bytes);  // AnnotationHandlers.cpp
}

void Session::deliverFrame(std::uint32_t frameId, FrameBytes bytes) {
    net::post(mExecutor, [self = shared_from_this(), frameId, bytes = std::move(bytes)] {
        self->sendFrame(frameId, bytes);
    });
}

void Session::deliverProgressiveFrame(std::uint32_t frameId, FrameBytes bytes,
                                      protocol::Progress progress) {
    net::post(mExecutor, [self = shared_from_this(), frameId, bytes = std::move(bytes),
                          progress = std::move(progress)] {
        // The frame's sample count and error go out just before it.
        if (bytes && !self->closing()) self->sendMessage(progress);
        self->sendFrame(frameId, bytes);
    });
}

void Session::deliverMessage(protocol::ServerMessage message) {
    net::post(mExecutor, [self = shared_from_this(), message = std::move(message)] {
        if (!self->closing()) self->sendMessage(message);
    });
}

void Session::watchedSessionEnded(std::string reason) {
    shutdown(std::move(reason));
}

}  // namespace obscura
