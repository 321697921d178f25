// A person's session through the real GLFW windows and keyboard (under Xvfb
// in CI): xdotool types the keys a person would into the far layer's window,
// and the log holds exactly the answers they mean. Then the person quits
// with Esc and Y, and `--resume` continues the session in new windows.
#include <sys/wait.h>

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/session/session_log.h"
#include "tests/test_support.h"

namespace catra {
namespace {

// Runs `catra ARGS` in the background, waits for its window, types `keys`
// (xdotool key names) into it with a pause after each, and waits for it to
// end. Returns the exit status; the output goes to OUT.
int drive(const std::string& args, const std::vector<std::string>& keys, const std::string& out) {
  std::string typed;
  // A key pressed before the next screen is up is discarded (so that an
  // early press never answers the next stimulus). "until:TEXT" waits (up to
  // 30 s) for TEXT in the output, which the person's observer prints and
  // flushes just before it puts a screen up (instructions, "answer N: TASK"
  // before each stimulus, "quit?"), then half a second more.
  for (const std::string& k : keys) {
    if (k.rfind("until:", 0) == 0) {
      typed += "for i in $(seq 1 600); do grep -q '" + k.substr(6) + "' " + out + " && break; sleep 0.05; done; sleep 0.5; ";
    } else {
      typed += "xdotool key --window \"$w\" " + k + "; sleep 0.4; ";
    }
  }
  const std::string script =
      std::string(CATRA_BINARY) + " " + args + " > " + out + " 2>&1 & pid=$!; " +
      "w=; for i in $(seq 1 200); do w=$(xdotool search --all --pid $pid --name 'far layer' 2>/dev/null | head -1); "
      "[ -n \"$w\" ] && break; sleep 0.05; done; [ -z \"$w\" ] && { kill $pid; exit 90; }; sleep 0.5; " +
      typed + "for i in $(seq 1 100); do kill -0 $pid 2>/dev/null || break; sleep 0.05; done; " +
      "kill -0 $pid 2>/dev/null && { kill $pid; exit 91; }; wait $pid";
  const int status = std::system(("timeout 60 bash -c " + test::shell_quote(script)).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<LoggedTrial> trials_of(const std::string& dir) {
  auto log = SessionLog::open(dir + "/session.sqlite");
  EXPECT_TRUE(log.ok()) << (log.ok() ? "" : log.error().message);
  if (!log.ok()) return {};
  auto t = log.value()->trials();
  return t.ok() ? t.value() : std::vector<LoggedTrial>{};
}

TEST(PersonSession, KeysInTheWindowAreTheLoggedAnswersAndAQuitResumes) {
  const std::string dir = test::temp_dir("person-session");
  const std::string session = dir + "/s";
  // The pupil task first: Enter on the instructions, then Y (seen) twice,
  // N (not seen) once, then Esc and Y: a safe quit after three answers.
  const int quit = drive("screen --observer human --prototype phone --strategy paper --windowed --out " + session,
                         {"until:to begin", "Return", "until:answer 1:", "y", "until:answer 2:", "y", "until:answer 3:", "n",
                          "until:answer 4:", "Escape", "until:quit?", "y"}, dir + "/first.txt");
  ASSERT_EQ(quit, 0) << test::read_text(dir + "/first.txt");
  const std::string first = test::read_text(dir + "/first.txt");
  EXPECT_NE(first.find("(stopped: quit)"), std::string::npos) << first;
  EXPECT_NE(first.find("catra screen --resume " + session), std::string::npos) << first;
  std::vector<LoggedTrial> t = trials_of(session);
  ASSERT_EQ(t.size(), 3u) << first;
  EXPECT_TRUE(t[0].trial.response.yes);
  EXPECT_TRUE(t[1].trial.response.yes);
  EXPECT_FALSE(t[2].trial.response.yes);
  for (const LoggedTrial& l : t) EXPECT_EQ(l.trial.presented.stimulus.task, Task::kPupil);
  // Each answer took the person some time (the keys came 0.4 s apart).
  EXPECT_GT(t[2].trial.session_time_s, 0.5);

  // Resumed in new windows: no instructions again (the task goes on), two
  // more answers (Y, and 1 which also means seen), then Q and Y quit again.
  const int resumed = drive("screen --resume " + session + " --windowed", {"until:answer 4:", "y", "until:answer 5:", "1", "until:answer 6:", "q", "until:quit?", "y"}, dir + "/second.txt");
  ASSERT_EQ(resumed, 0) << test::read_text(dir + "/second.txt");
  const std::string second = test::read_text(dir + "/second.txt");
  EXPECT_NE(second.find("resumed after 3 logged responses"), std::string::npos) << second;
  t = trials_of(session);
  ASSERT_EQ(t.size(), 5u) << second;
  EXPECT_TRUE(t[3].trial.response.yes);
  EXPECT_TRUE(t[4].trial.response.yes);
  EXPECT_GT(t[4].trial.session_time_s, t[2].trial.session_time_s);
}

}  // namespace
}  // namespace catra
