// Errors as values for planner/ (architecture.md, "Decisions taken"). The
// planner may not include engine/, so it carries its own copy of the shape of
// engine/core/error.h: an `Error` with a message naming the dimension,
// parameter or value and the rule it breaks, a `Result<T>` holding a value or
// an Error, and a `Status` (a Result without a value). The engine converts by
// message.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace catra::planner {

struct Error {
  std::string message;
};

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

class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT
  bool ok() const { return !error_.has_value(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

}  // namespace catra::planner
