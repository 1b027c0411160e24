// Runs the GL tier with one context current on the main thread.
#include <cstdio>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/gpu/EglContext.h"

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    auto context = obscura::EglContext::create();
    if (!context) {
        std::fprintf(stderr, "No GL context: %s\n", context.message().c_str());
        return 1;
    }
    std::fprintf(stderr, "GL: %s\n", context->describe().c_str());
    const int result = RUN_ALL_TESTS();
    obscura::test::releaseSharedRenderer();
    return result;
}
