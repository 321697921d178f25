#include "report/chromium.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace catra::report {
namespace {

namespace fs = std::filesystem;

// Ctrl-C or a TERM while the browser runs: it is in a process group of its
// own (so that a timeout ends its helpers too), so the terminal's signal
// does not reach it; the wait sees this flag and ends the group itself.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) all.push_back(line);
  std::string out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k) out += "\n  " + all[k];
  return out;
}

// Runs chromium with `args` (after the fixed ones), waiting up to timeout_s.
Status run_chromium(std::vector<std::string> args, const std::string& output, const std::string& work_dir,
                    int timeout_s) {
  const std::string binary = chromium_binary();
  const std::string profile = (fs::path(work_dir) / "chromium-profile").string();
  const std::string log = (fs::path(work_dir) / "chromium.log").string();
  std::vector<std::string> argv = {binary,
                                   "--headless",
                                   "--no-sandbox",
                                   "--disable-gpu",
                                   "--no-first-run",
                                   "--disable-extensions",
                                   "--disable-background-networking",
                                   "--host-resolver-rules=MAP * ~NOTFOUND",
                                   "--user-data-dir=" + profile};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_argv;
  for (std::string& a : argv) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);

  std::error_code ec;
  fs::remove(output, ec);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The browser's chatter (D-Bus, GPU) goes to the log, not the terminal.
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group, so that a timeout ends the browser's helpers too.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, binary.c_str(), &actions, &attr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    return Error{"cannot start " + binary + " (" + std::string(std::strerror(rc)) +
                 "): install Debian's chromium (scripts/install-deps.sh) or set CATRA_CHROMIUM"};
  }
  g_interrupted = 0;
  struct sigaction on{}, old_int{}, old_term{};
  on.sa_handler = on_interrupt;
  sigemptyset(&on.sa_mask);
  sigaction(SIGINT, &on, &old_int);
  sigaction(SIGTERM, &on, &old_term);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  int status = 0;
  std::string stopped;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      stopped = "cannot wait for " + binary + " (" + std::string(std::strerror(errno)) + ")";
      break;
    }
    if (g_interrupted) {
      stopped = "interrupted";
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      stopped = binary + " did not finish within " + std::to_string(timeout_s) + " s; its log:" + tail_of(log, 8);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The browser's helpers may outlive it: the whole group ends here.
  kill(-pid, SIGKILL);
  if (!stopped.empty()) waitpid(pid, &status, 0);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (!stopped.empty()) return Error{stopped};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return Error{binary + " failed (status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                 "); its log:" + tail_of(log, 8)};
  }
  if (!fs::is_regular_file(output, ec) || fs::file_size(output, ec) == 0) {
    return Error{binary + " wrote no " + output + "; its log:" + tail_of(log, 8)};
  }
  return {};
}

// A file: URL of the absolute path, every byte but RFC 3986's unreserved
// characters and '/' percent-encoded: a folder named "a#b" or "50%" must
// not turn into a fragment or an escape.
std::string file_url(const std::string& path) {
  static const char* const kHex = "0123456789ABCDEF";
  std::string url = "file://";
  for (unsigned char c : fs::absolute(path).lexically_normal().string()) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      url += static_cast<char>(c);
    } else {
      url += '%';
      url += kHex[c >> 4];
      url += kHex[c & 15];
    }
  }
  return url;
}

}  // namespace

std::string chromium_binary() {
  const char* env = std::getenv("CATRA_CHROMIUM");
  return env != nullptr && *env != '\0' ? env : "chromium";
}

Status print_pdf(const std::string& html_path, const std::string& pdf_path, const std::string& work_dir, int timeout_s) {
  const std::string out = fs::absolute(pdf_path).string();
  return run_chromium({"--no-pdf-header-footer", "--print-to-pdf=" + out, file_url(html_path)}, out, work_dir, timeout_s);
}

Status screenshot(const std::string& html_path, const std::string& png_path, int width_px, int height_px,
                  const std::string& work_dir, int timeout_s) {
  const std::string out = fs::absolute(png_path).string();
  return run_chromium({"--hide-scrollbars", "--force-device-scale-factor=1",
                       "--window-size=" + std::to_string(width_px) + "," + std::to_string(height_px),
                       "--screenshot=" + out, file_url(html_path)},
                      out, work_dir, timeout_s);
}

}  // namespace catra::report
