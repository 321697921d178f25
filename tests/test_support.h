// Helpers shared by the tests: temporary folders, running the catra binary,
// the example eyes under tests/golden/eyes.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace catra::test {

// A fresh, empty folder under the system temp dir, named after the test;
// removed when every test of the process has passed.
std::string temp_dir(const std::string& name);
// A folder of inputs that every test process of a suite shares, made once
// per catra binary and `spec` and returned read-only to the rest.
//
// ctest runs each test in a process of its own (gtest_discover_tests), so a
// suite's SetUpTestSuite runs again for every one of its tests: the study and
// export suites spent most of their time making the same sessions over and
// over. Here the first process that needs the fixture calls `make(dir)`
// (which fills `dir` and returns whether it succeeded) under a lock while the
// others wait, and a later process finds it made. It lives under the build
// folder (test-fixtures/NAME) and is made anew when the catra binary (its
// size and modification time) or `spec` (the text that says what the
// fixture holds: a study file, the sessions' options) changes. A failed
// `make` leaves nothing behind, so the next process tries again. Tests must
// not change what is in it: copy what a test changes into its temp_dir.
std::string shared_fixture(const std::string& name, const std::string& spec,
                           const std::function<bool(const std::string& dir)>& make);
// Path of an example eye file, e.g. eye_path("e2-nuclear").
std::string eye_path(const std::string& name);
// Writes text to a file (creating folders); returns the path.
std::string write_text(const std::string& path, const std::string& text);
std::string read_text(const std::string& path);

// `s` single-quoted for the shell (a quote inside is closed, escaped, reopened).
std::string shell_quote(const std::string& s);
bool contains(const std::string& haystack, const std::string& needle);

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `catra ARGS` (ARGS already shell-quoted) and collects its output.
RunResult run_catra(const std::string& args);
// The same, with the working folder `cwd`.
RunResult run_catra_in(const std::string& cwd, const std::string& args);

// The reference pages (docs/): the text of docs/PAGE, e.g. "eye-file.md".
std::string docs_page(const std::string& page);
// The fenced code blocks of a page that each follow a line
// `<!-- example: NAME -->` (the block's text, without its fences).
std::vector<std::string> doc_examples(const std::string& page_text, const std::string& name);
// Whether the page names `key` in backticks.
bool doc_names(const std::string& page_text, const std::string& key);

}  // namespace catra::test
