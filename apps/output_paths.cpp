#include "apps/output_paths.h"

#include <filesystem>
#include <system_error>

namespace catra {

namespace fs = std::filesystem;

Status make_parent_folders(const std::string& option, const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return {};
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) return Error{option + " " + path + ": cannot make its parent folder: " + ec.message()};
  return {};
}

Status make_folder(const std::string& option, const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) return Error{option + " " + path + ": cannot be made: " + ec.message()};
  return {};
}

}  // namespace catra
