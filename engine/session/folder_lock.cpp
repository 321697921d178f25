#include "engine/session/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace catra {

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FolderLock::~FolderLock() {
  // Closing the descriptor releases the flock.
  if (fd_ >= 0) ::close(fd_);
}

Result<FolderLock> FolderLock::acquire(const std::string& dir, const std::string& what) {
  const std::string path = dir + "/" + kFileName;
  // O_CLOEXEC: a child process (a viewer, mpirun's helpers) must not inherit
  // the lock and keep it after catra ends.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    if (err == EACCES || err == EROFS || err == EPERM) {
      // A read-only folder (permissions, a read-only mount): nothing was
      // written; the folder as it is can be copied and continued elsewhere.
      return Error{dir + ": the folder cannot be written (" + std::strerror(err) + "; catra needs its lock file " +
                   kFileName + " there): the " + what + " is untouched; make the folder writable, or copy it to one " +
                   "that is, and run again"};
    }
    return Error{dir + ": cannot take the " + what + " folder's lock " + path + ": " + std::strerror(err)};
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string holder;
    if (err == EWOULDBLOCK) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      if (n > 0) holder = std::string(buf, static_cast<std::size_t>(n));
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    }
    ::close(fd);
    if (err == EWOULDBLOCK) {
      return Error{dir + ": the " + what + " is in use by " +
                   (holder.empty() ? std::string("another process") : "process " + holder) +
                   " (one catra at a time may write a " + what + " folder; wait for it to end, or stop it)"};
    }
    return Error{dir + ": cannot lock " + path + ": " + std::strerror(err)};
  }
  // Ours now: say who holds it. A failure here only loses the holder's name.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd, pid.data(), pid.size(), 0);
  }
  return FolderLock(fd);
}

}  // namespace catra
