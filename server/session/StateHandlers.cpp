// The session's view-state handlers: each edit is checked once, through the
// one protocol-to-domain mapping (ProtocolMapping.h), becomes the session's
// state and goes to the render service, which draws the newest state only.
// Pick reads the state.
#include <algorithm>

#include "obscura/protocol/ParameterValidation.h"
#include "obscura/session/PickRay.h"
#include "obscura/session/ProtocolMapping.h"
#include "obscura/session/Session.h"

namespace obscura {

using protocol::ErrorCode;

void Session::on(std::uint32_t seq, const protocol::SetCamera& m) {
    Camera camera = cameraFrom(m);
    if (Status st = camera.validate(); !st)
        return sendError(seq, ErrorCode::BadValue, st.message(), "eye");
    mState.camera = camera;
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::SetLight& m) {
    mState.light = m;
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::SetTransferFunction& m) {
    const bool data = m.domain == protocol::TfDomain::Data;
    if (data && !mHasDataset)
        return sendError(seq, ErrorCode::BadState, "domain data needs an open dataset", "domain");
    const ValueRange range = mHasDataset ? mState.volume->valueRange() : ValueRange{0.0, 1.0};
    auto tf = transferFunctionFrom(m, range);
    if (!tf) return sendError(seq, ErrorCode::BadValue, tf.message(), "points");
    mState.transferFunction = std::move(*tf);
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::SetMethod& m) {
    auto valid = protocol::validateSetMethod(mContext.renderService.methods(), m);
    if (!valid)
        return sendError(seq, valid.error().code, valid.error().message, valid.error().field);
    mState.method = m.name;
    // Completed with defaults; the render thread turns it into the method's
    // ParameterValues.
    mState.parameters = *valid;
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::SetViewport& m) {
    mState.viewport = {static_cast<int>(m.width), static_cast<int>(m.height)};
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::SetQuality& m) {
    if (refuseEncoding(seq, m.encoding)) return;  // VideoHandlers.cpp
    mState.quality = m;
    submitState(seq);
}

void Session::on(std::uint32_t seq, const protocol::RequestStill&) {
    requestStill(seq, false);
}

void Session::on(std::uint32_t seq, const protocol::Screenshot& m) {
    if (requestStill(seq, true) && m.annotate) armAnnotation(seq);  // AnnotationHandlers.cpp
}

bool Session::requestStill(std::uint32_t seq, bool screenshot) {
    if (!mHasDataset) {
        sendError(seq, ErrorCode::BadState, "no dataset open");
        return false;
    }
    const auto pixels = static_cast<std::uint64_t>(mState.viewport.x) *
                        static_cast<std::uint64_t>(mState.viewport.y);
    if (pixels > mContext.service.maxStillPixels) {
        sendError(seq, ErrorCode::TooLarge,
                  "a still of " + std::to_string(pixels) + " pixels is over max_still_pixels (" +
                      std::to_string(mContext.service.maxStillPixels) + ")");
        return false;
    }
    if (!mContext.renderService.requestStill(mClientId, seq, screenshot)) {
        sendError(seq, ErrorCode::BadState, "a still is waiting already: one at a time");
        return false;
    }
    return true;
}

void Session::on(std::uint32_t seq, const protocol::RemoveMesh& m) {
    const auto before = mState.meshes.size();
    std::erase_if(mState.meshes, [&](const MeshInstance& x) { return x.name == m.name; });
    if (mState.meshes.size() == before)
        return sendError(seq, ErrorCode::NotFound, "no mesh '" + m.name + "'", "name");
    submitState(seq);
}

void Session::on(std::uint32_t, const protocol::Pick& m) {
    if (!mHasDataset) return sendError(m.seq, ErrorCode::BadState, "no dataset open");
    if (!m.view.empty()) return pickOnView(m);  // ViewHandlers.cpp
    if (m.x >= static_cast<std::uint32_t>(mState.viewport.x))
        return sendError(m.seq, ErrorCode::OutOfRange, "x must be below the viewport width", "x");
    if (m.y >= static_cast<std::uint32_t>(mState.viewport.y))
        return sendError(m.seq, ErrorCode::OutOfRange, "y must be below the viewport height", "y");
    // One ray on the CPU: microseconds even for large volumes, so it runs
    // right here on the strand.
    const auto hit = pickRay(mState, {static_cast<int>(m.x), static_cast<int>(m.y)});
    protocol::PickResult result;
    result.seq = m.seq;
    result.hit = hit.has_value();
    if (hit) {
        result.position = {hit->world.x, hit->world.y, hit->world.z};
        result.voxel = hit->voxel;
        result.value = hit->value;
    }
    sendMessage(result);
}

}  // namespace obscura
