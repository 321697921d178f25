// One writer per session folder (issue 12). A lock file, DIR/.catra.lock,
// held with flock(2) for as long as the process runs; the kernel drops it
// when the process ends in any way, kill -9 included, so a crashed session
// never needs its lock cleared by hand. The file holds the holder's process
// id, so that a second process can say who has the folder.
//
// flock is advisory: it stops other catra processes, not other programs.
#pragma once

#include <string>

#include "engine/base/error.h"

namespace catra {

class FolderLock {
 public:
  FolderLock() = default;
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  // Takes the lock of the existing folder `dir` without waiting. `what`
  // names the folder in messages ("session", "study"). Fails, touching
  // nothing else in the folder, when another process holds it: "DIR: the
  // session is in use by process N".
  static Result<FolderLock> acquire(const std::string& dir, const std::string& what);

  bool held() const { return fd_ >= 0; }
  static constexpr const char* kFileName = ".catra.lock";

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace catra
