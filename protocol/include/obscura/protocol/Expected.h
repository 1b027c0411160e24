#pragma once
// Expected<T, E>: a value or an error, the protocol's failure channel. The
// protocol library stands alone (no server headers), hence its own type; it
// mirrors the subset of std::expected (C++23) the callers need.
#include <type_traits>
#include <utility>
#include <variant>

#include "obscura/protocol/DecodeError.h"

namespace obscura::protocol {

template <typename T, typename E = DecodeError>
class [[nodiscard]] Expected {
    static_assert(!std::is_same_v<T, E>, "value and error types must differ");

  public:
    Expected(T value) : mState(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit
    Expected(E error) : mState(std::in_place_index<1>, std::move(error)) {}  // NOLINT: implicit

    bool ok() const { return mState.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { return std::get<0>(mState); }
    const T& value() const& { return std::get<0>(mState); }
    T&& value() && { return std::get<0>(std::move(mState)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }

    const E& error() const { return std::get<1>(mState); }

  private:
    std::variant<T, E> mState;
};

// Success without a value.
template <typename E>
class [[nodiscard]] Expected<void, E> {
  public:
    Expected() = default;
    Expected(E error) : mError(std::move(error)), mOk(false) {}  // NOLINT: implicit
    bool ok() const { return mOk; }
    explicit operator bool() const { return ok(); }
    const E& error() const { return mError; }

  private:
    E mError{};
    bool mOk = true;
};

}  // namespace obscura::protocol
