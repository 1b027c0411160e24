#pragma once
// How the lhist method gets its preprocessing for a frame, and how a process
// provides it: lhist's part of the generic background services
// (obscura/render/BackgroundTasks.h), so that nothing outside this module
// knows of lhist.
#include "obscura/render/BackgroundTasks.h"
#include "obscura/render/RenderContext.h"
#include "obscura/util/Result.h"
#include "render/lhist/LhistStore.h"

namespace obscura {

// The TF-independent preprocessing of the frame's volume, from the process's
// LhistStore. In the server it runs in the background: until it is done,
// `ready` is null with the task's progress filled in, and the context records
// it as its pending task. Without a store (CLI tools without one, GL tests)
// it is computed here, synchronously, progress on stderr. A cancelled or
// failed task is answered as pending, so that the method draws the same
// fallback and frames keep coming; only the render service, which tells the
// client, sees `failed`. Fails only for invalid parameters.
Result<LhistAvailability> lhistPreprocessing(RenderContext& context,
                                             const LhistParameters& parameters);

// Adds the process's LhistStore to `services`.
void addLhistStore(BackgroundServices& services, const BackgroundServiceOptions& options);

}  // namespace obscura
