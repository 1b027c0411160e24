#pragma once
// Creates the headless context for a command-line tool and reports the device.
#include <string>

#include "obscura/gpu/EglContext.h"

namespace obscura {

// Prints "GPU: <renderer> ..." to stderr; returns the error otherwise.
Result<EglContext> openGlSession(const std::string& device, bool quiet = false);

}  // namespace obscura
