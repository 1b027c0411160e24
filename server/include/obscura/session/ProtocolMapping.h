#pragma once
// The one mapping from protocol messages to the render core's types:
// camera, light and transfer function. The protocol decoder has already
// checked every number's range; what is checked here needs the render
// types (a camera that can be looked through, a transfer function's
// points in the dataset's units).
#include "obscura/protocol/ClientMessages.h"
#include "obscura/render/Camera.h"
#include "obscura/render/Light.h"
#include "obscura/render/TransferFunction.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// Look-at or orbit pose, field of view and projection (not yet validated:
// Camera::validate() says whether it can be rendered).
Camera cameraFrom(const protocol::SetCamera& message);

// Camera-space lights follow `camera`: x right, y up, -z forward; the
// camera-space direction (0, 0, -1) is the headlight.
Light lightFrom(const protocol::SetLight& message, const Camera& camera);

// Points in the normalised domain, or in data units mapped through `range`.
Result<TransferFunction> transferFunctionFrom(const protocol::SetTransferFunction& message,
                                              ValueRange range);

}  // namespace obscura
