#include "GlSession.h"

#include <cstdio>

namespace obscura {

Result<EglContext> openGlSession(const std::string& device, bool quiet) {
    EglOptions options;
    options.device = device;
    auto context = EglContext::create(options);
    if (!context) return context.error();
    if (!quiet) std::fprintf(stderr, "GPU: %s\n", context->describe().c_str());
    return context;
}

}  // namespace obscura
