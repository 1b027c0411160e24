#pragma once
// A GTest fixture that starts one obscura-server child per test and requires
// it to shut down cleanly (SIGTERM, exit status 0) at the end, so every test
// also checks the graceful shutdown after what it did.
#include <memory>

#include <gtest/gtest.h>

#include "ServerProcess.h"

namespace obscura::test {

class ServerFixture : public ::testing::Test {
  protected:
    void SetUp() override {
        server = std::make_unique<ServerProcess>();
        ASSERT_TRUE(server->ok()) << "obscura-server did not start";
    }
    void TearDown() override {
        if (server) {
            EXPECT_EQ(server->stop(), 0) << "server did not shut down cleanly";
        }
    }
    std::unique_ptr<ServerProcess> server;
};

}  // namespace obscura::test
