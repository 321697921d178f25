#include "engine/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace catra {

namespace {

std::string temporary_name(const std::string& path) {
  // Keeps the extension so writers that choose a format by it still can.
  // Appended piece by piece: GCC 12 at -O3 misreads a chain of operator+ as
  // an overlapping memcpy (-Werror=restrict, GCC bug 105329).
  const std::filesystem::path p(path);
  std::string name = ".";
  name += p.stem().string();
  name += ".partial-";
  name += std::to_string(::getpid());
  name += p.extension().string();
  return (p.parent_path() / name).string();
}

Status sync_and_rename(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return Error{path + ": cannot be written: " + why};
  }
  return {};
}

}  // namespace

Status write_file_atomically(const std::string& path, const std::string& contents) {
  const std::string tmp = temporary_name(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return Error{path + ": cannot be written: " + std::strerror(errno)};
  const bool ok = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    return Error{path + ": cannot be written (disk full?)"};
  }
  return sync_and_rename(tmp, path);
}

Status write_path_atomically(const std::string& path, const std::function<Status(const std::string&)>& write) {
  const std::string tmp = temporary_name(path);
  Status s = write(tmp);
  if (!s.ok()) {
    std::remove(tmp.c_str());
    return s;
  }
  return sync_and_rename(tmp, path);
}

int remove_partial_files(const std::string& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".partial-") != std::string::npos && e.is_regular_file(ec)) {
      removed += std::filesystem::remove(e.path(), ec) ? 1 : 0;
    }
  }
  return removed;
}

}  // namespace catra
