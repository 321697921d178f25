#include "apps/subject_id.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/atomic_file.h"
#include "engine/core/digest.h"

namespace catra {

Result<std::string> subject_salt(const std::string& file, bool make_if_missing) {
  std::string path = file;
  if (path.empty()) {
    const char* xdg = std::getenv("XDG_CONFIG_HOME");
    const char* home = std::getenv("HOME");
    if ((!xdg || !*xdg) && (!home || !*home)) {
      return Error{"no --subject-salt file given and no HOME to keep one in"};
    }
    path = (xdg && *xdg ? std::string(xdg) : std::string(home) + "/.config") + "/catra/subject-salt";
    if (!std::filesystem::exists(path)) {
      if (!make_if_missing) {
        return Error{"no salt file " + path + " on this machine; give the one the sessions were hashed with as --subject-salt FILE"};
      }
      std::error_code ec;
      std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
      if (ec) return Error{"cannot make the folder of the salt file " + path + ": " + ec.message()};
      CATRA_TRY(write_file_atomically(path, to_hex(random_bytes(32)) + "\n"));
      std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write, ec);
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"--subject-salt " + path + ": cannot be read"};
  std::ostringstream text;
  text << in.rdbuf();
  std::string salt = text.str();
  while (!salt.empty() && (salt.back() == '\n' || salt.back() == '\r')) salt.pop_back();
  if (salt.size() < 16) return Error{"--subject-salt " + path + ": must hold at least 16 characters"};
  return salt;
}

std::string hashed_subject(const std::string& salt, const std::string& id) {
  return "hmac-sha256:" + hmac_sha256_hex(salt, id);
}

}  // namespace catra
