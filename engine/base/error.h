// Errors as values, the one thing every folder shares (docs/architecture.md,
// "Errors"): bad input is an `Error` carried by a `Result<T>` up to the
// command, which prints it and exits with status 2; a broken invariant is a
// CATRA_CHECK failure (a bug: the program aborts). No exception crosses a
// folder. This folder is its own target (catra_base) so that planner/ can use
// these types without seeing anything of the engine.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace catra {

// Bad input: the message names the file, key or option (or the dimension,
// parameter or value in the planner) and the rule it breaks.
struct Error {
  std::string message;
};

// A value or an Error.
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT
  bool ok() const { return v_.index() == 0; }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const Error& error() const { return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> v_;
};

// A Result without a value: ok, or an Error.
class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT
  bool ok() const { return !error_.has_value(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

[[noreturn]] inline void check_failed(const char* expr, const char* file, int line,
                                      const std::string& what) {
  std::fprintf(stderr, "catra: internal error: CATRA_CHECK(%s) failed at %s:%d %s\n", expr, file,
               line, what.c_str());
  std::abort();
}

}  // namespace catra

// An invariant of the program (not of its input). Failing it is a bug.
#define CATRA_CHECK(cond, ...)                                                  \
  do {                                                                          \
    if (!(cond)) ::catra::check_failed(#cond, __FILE__, __LINE__, std::string{__VA_ARGS__}); \
  } while (0)

// Propagate an error from a Result or Status expression.
#define CATRA_TRY(expr)                          \
  do {                                           \
    auto&& catra_try_r_ = (expr);                \
    if (!catra_try_r_.ok()) return catra_try_r_.error(); \
  } while (0)
