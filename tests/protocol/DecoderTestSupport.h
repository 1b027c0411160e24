#pragma once
// Assertions for refused messages: code and field must both match, and the
// failure message names the input.
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/ServerCodec.h"

namespace obscura::protocol::test {

inline DecodeError clientError(std::string_view text, const Limits& limits = {}) {
    auto result = decodeClientMessage(text, limits);
    if (result) {
        ADD_FAILURE() << "accepted: " << text;
        return {};
    }
    return result.error();
}

inline DecodeError serverError(std::string_view text, const Limits& limits = {}) {
    auto result = decodeServerMessage(text, limits);
    if (result) {
        ADD_FAILURE() << "accepted: " << text;
        return {};
    }
    return result.error();
}

inline ClientMessage clientOk(std::string_view text, const Limits& limits = {}) {
    auto result = decodeClientMessage(text, limits);
    if (!result) {
        ADD_FAILURE() << "refused: " << text << " -> " << toString(result.error().code) << " '"
                      << result.error().field << "': " << result.error().message;
        return ClientBye{};
    }
    return result->message;
}

}  // namespace obscura::protocol::test

#define EXPECT_CLIENT_REFUSED(text, expectedCode, expectedField)                             \
    do {                                                                                     \
        const auto e_ = ::obscura::protocol::test::clientError(text);                        \
        EXPECT_EQ(toString(e_.code), toString(expectedCode)) << (text) << " " << e_.message; \
        EXPECT_EQ(e_.field, expectedField) << (text);                                        \
    } while (0)

#define EXPECT_SERVER_REFUSED(text, expectedCode, expectedField)                             \
    do {                                                                                     \
        const auto e_ = ::obscura::protocol::test::serverError(text);                        \
        EXPECT_EQ(toString(e_.code), toString(expectedCode)) << (text) << " " << e_.message; \
        EXPECT_EQ(e_.field, expectedField) << (text);                                        \
    } while (0)
