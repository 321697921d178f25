// The subcommands of `catra` (session-output.md, "The command line"). Each
// registers its options on the CLI11 app and returns the exit status:
// 0 success, 2 bad input (a message naming the file, key or option and the
// rule), 1 any other failure.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace catra {

using CommandRun = std::function<int()>;

CommandRun add_screen_command(CLI::App& app);
CommandRun add_truth_command(CLI::App& app);
CommandRun add_score_command(CLI::App& app);
CommandRun add_study_command(CLI::App& app);
CommandRun add_quest_command(CLI::App& app);
CommandRun add_calibrate_command(CLI::App& app);
CommandRun add_display_command(CLI::App& app);
CommandRun add_export_command(CLI::App& app);
CommandRun add_render_command(CLI::App& app);
CommandRun add_report_command(CLI::App& app);

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace catra
