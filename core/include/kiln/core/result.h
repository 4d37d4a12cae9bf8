// kiln/core/result.h — the error type that crosses every module boundary.
//
// Library functions that can fail on user data return Result<T>: a value, or an Error carrying a code
// (which the command line maps to its exit code, docs/cli.md) and a one-line message that names the file
// and the problem ("scene.gltf: accessor 3 (POSITION) runs past the end of buffer view 1").
// No exceptions cross a module boundary.
#pragma once

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace kiln {

enum class ErrorCode {
  internal,   // a bug or an unexpected system failure (exit code 1)
  usage,      // a bad command line or option value (exit code 2)
  bad_input,  // an input file is unreadable, malformed or unsupported (exit code 3)
  io,         // an output could not be written (exit code 1)
  cancelled,  // the user stopped the job (Ctrl-C or a progress callback returned false; exit code 130)
};

constexpr std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::internal: return "internal error";
    case ErrorCode::usage: return "usage error";
    case ErrorCode::bad_input: return "bad input";
    case ErrorCode::io: return "i/o error";
    case ErrorCode::cancelled: return "cancelled";
  }
  return "unknown error";
}

// The process exit code documented in docs/cli.md for each error code.
constexpr int exit_code(ErrorCode code) {
  switch (code) {
    case ErrorCode::usage: return 2;
    case ErrorCode::bad_input: return 3;
    case ErrorCode::cancelled: return 130;
    case ErrorCode::internal:
    case ErrorCode::io: return 1;
  }
  return 1;
}

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;  // one line, no trailing newline
};

// "<file>: <problem>", the form of every bad-input message.
inline Error bad_input(std::string_view file, std::string_view problem) {
  return {ErrorCode::bad_input, std::string(file) + ": " + std::string(problem)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    assert(!ok_);
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace kiln
