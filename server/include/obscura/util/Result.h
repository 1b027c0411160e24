#pragma once
// Result<T>: the failure channel for errors caused by input or the environment
// (bad file, shader compile, EGL init). Broken invariants use OBSCURA_CHECK.
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace obscura {

struct Error {
    std::string message;
};

// Builds an Error; messages follow "Class::method(): what went wrong".
inline Error makeError(std::string message) {
    return Error{std::move(message)};
}

template <typename T>
class [[nodiscard]] Result {
  public:
    Result(T value) : mState(std::move(value)) {}      // NOLINT: implicit by design
    Result(Error error) : mState(std::move(error)) {}  // NOLINT: implicit by design

    bool ok() const { return std::holds_alternative<T>(mState); }
    explicit operator bool() const { return ok(); }

    T& value() & { return std::get<T>(mState); }
    const T& value() const& { return std::get<T>(mState); }
    T&& value() && { return std::get<T>(std::move(mState)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }

    const Error& error() const { return std::get<Error>(mState); }
    const std::string& message() const { return error().message; }

  private:
    std::variant<T, Error> mState;
};

// Result<void> equivalent.
class [[nodiscard]] Status {
  public:
    Status() = default;
    Status(Error error) : mError(std::move(error)) {}  // NOLINT: implicit by design
    bool ok() const { return !mError.has_value(); }
    explicit operator bool() const { return ok(); }
    const std::string& message() const { return mError->message; }
    const Error& error() const { return *mError; }

  private:
    std::optional<Error> mError;
};

}  // namespace obscura
