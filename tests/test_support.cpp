#include "tests/test_support.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

namespace catra::test {

namespace {

// The folders temp_dir() made in this process: removed once every test of
// the process has passed (ctest runs one test per process), kept for a look
// when one failed. Without this every run of the suite left about 300
// folders in /tmp.
std::vector<std::filesystem::path>& made_dirs() {
  static std::vector<std::filesystem::path> dirs;
  return dirs;
}

class RemoveTempDirsWhenPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ignored;
    for (const auto& d : made_dirs()) std::filesystem::remove_all(d, ignored);
  }
};

[[maybe_unused]] ::testing::Environment* const kRemoveTempDirs =
    ::testing::AddGlobalTestEnvironment(new RemoveTempDirsWhenPassed);

}  // namespace

std::string temp_dir(const std::string& name) {
  // The process id keeps tests that ctest runs side by side apart.
  const auto dir = std::filesystem::temp_directory_path() / ("catra-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  made_dirs().push_back(dir);
  return dir.string();
}

std::string shared_fixture(const std::string& name, const std::string& spec,
                           const std::function<bool(const std::string& dir)>& make) {
  namespace fs = std::filesystem;
  struct stat binary {};
  if (::stat(CATRA_BINARY, &binary) != 0) {
    ADD_FAILURE() << CATRA_BINARY << " is missing";
    return "";
  }
  // What the fixture depends on: the binary that made it and what it holds.
  const std::string identity = std::to_string(binary.st_size) + ":" + std::to_string(binary.st_mtim.tv_sec) + "." +
                               std::to_string(binary.st_mtim.tv_nsec) + "\n" + spec;
  const fs::path root = fs::path(CATRA_FIXTURE_ROOT) / name;
  fs::create_directories(root);
  // flock on a file beside the fixture: held while it is checked or made, and
  // dropped by the kernel however this process ends.
  const int lock = ::open((root / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
    ADD_FAILURE() << "cannot lock " << (root / ".lock");
    if (lock >= 0) ::close(lock);
    return "";
  }
  const fs::path dir = root / "made";
  const fs::path stamp = root / "identity";
  if (!(fs::exists(dir) && fs::exists(stamp) && read_text(stamp.string()) == identity)) {
    std::error_code ignored;
    fs::remove(stamp, ignored);
    fs::remove_all(dir, ignored);
    fs::create_directories(dir);
    if (!make(dir.string())) {
      fs::remove_all(dir, ignored);
      ::close(lock);
      ADD_FAILURE() << "making the shared fixture " << name << " failed";
      return "";
    }
    // The stamp last: a process killed while making leaves no stamp, and the
    // next one makes the fixture again.
    write_text(stamp.string(), identity);
  }
  ::close(lock);
  return dir.string();
}

std::string eye_path(const std::string& name) { return std::string(CATRA_TEST_DATA) + "/eyes/" + name + ".toml"; }

std::string write_text(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunResult run_catra(const std::string& args) { return run_catra_in("", args); }

RunResult run_catra_in(const std::string& cwd, const std::string& args) {
  static int counter = 0;
  const std::string errfile = (std::filesystem::temp_directory_path() /
                               ("catra-test-stderr-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
                                  .string();
  const std::string cmd = (cwd.empty() ? "" : "cd " + shell_quote(cwd) + " && ") + std::string(CATRA_BINARY) + " " +
                          args + " 2>" + errfile;
  RunResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_text(errfile);
  std::filesystem::remove(errfile);
  return r;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::string docs_page(const std::string& page) { return read_text(std::string(CATRA_DOCS_DIR) + "/" + page); }

std::vector<std::string> doc_examples(const std::string& page_text, const std::string& name) {
  std::vector<std::string> blocks;
  const std::string marker = "<!-- example: " + name + " -->";
  std::size_t at = 0;
  while ((at = page_text.find(marker, at)) != std::string::npos) {
    at += marker.size();
    // The marker's line ends; the next line opens the fence (```toml, ```json).
    const std::size_t fence = page_text.find("\n```", at);
    if (fence == std::string::npos || page_text.find_first_not_of(" \t\r", at) != fence) break;
    const std::size_t body = page_text.find('\n', fence + 1);
    const std::size_t close = page_text.find("\n```", body);
    if (body == std::string::npos || close == std::string::npos) break;
    blocks.push_back(page_text.substr(body + 1, close - body));
    at = close + 4;
  }
  return blocks;
}

bool doc_names(const std::string& page_text, const std::string& key) {
  return page_text.find("`" + key + "`") != std::string::npos;
}

}  // namespace catra::test
