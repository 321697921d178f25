// catra: measuring cataracts with a light-field display and a person's answers.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <map>
#include <string>

#include "apps/commands.h"
#include "engine/core/version.h"

int main(int argc, char** argv) {
  CLI::App app{"catra: map a cataract (opacity, attenuation, contrast, PSF) across the lens "
               "from a person's answers on a light-field display"};
  app.set_version_flag("--version", std::string("catra ") + catra::kSoftwareVersion);
  app.require_subcommand(1);
  std::map<const CLI::App*, catra::CommandRun> runs;
  auto add = [&](auto adder) {
    const std::size_t before = app.get_subcommands({}).size();
    catra::CommandRun run = adder(app);
    runs[app.get_subcommands({})[before]] = run;
  };
  add(catra::add_screen_command);
  add(catra::add_truth_command);
  add(catra::add_score_command);
  add(catra::add_study_command);
  add(catra::add_quest_command);
  add(catra::add_calibrate_command);
  add(catra::add_display_command);
  add(catra::add_export_command);
  add(catra::add_render_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return catra::kExitBadInput;
  }
  // Nothing reaches std::terminate: every command reports its bad input
  // itself (exit 2); what escapes is a fault of the machine (no memory, a
  // file system refusing) or of catra, said in one line with exit 1.
  try {
    for (const CLI::App* sub : app.get_subcommands()) return runs.at(sub)();
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "catra: a file operation failed: %s\n", e.what());
    return catra::kExitFailure;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "catra: out of memory\n");
    return catra::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "catra: internal error (please report it): %s\n", e.what());
    return catra::kExitFailure;
  }
  return catra::kExitBadInput;
}
