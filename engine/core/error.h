// Errors as values (architecture.md, "Decisions taken"): bad input is an
// `Error` carried by a `Result<T>` up to the command, which prints it and exits
// with status 2; a broken invariant is a CATRA_CHECK failure (a bug, status 1).
// No exception crosses a folder.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "planner/planner_error.h"

namespace catra {

// One error type for the whole project. It is defined in planner/ (which may
// include nothing of the engine) and used here under the engine's names:
// Error (bad input, its message naming file, key or option and rule),
// Result<T> (a value or an Error) and Status (a Result without a value).
using Error = planner::Error;
template <class T>
using Result = planner::Result<T>;
using Status = planner::Status;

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
