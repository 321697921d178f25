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
  // Named "catra" rather than argv[0], so that usage lines say `catra`, not
  // the path the binary was started by (build/apps/catra).
  CLI::App app{"catra: map a cataract (opacity, attenuation, contrast, PSF) across the lens "
               "from a person's answers on a light-field display",
               "catra"};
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
  add(catra::add_report_command);
  // A first word that is neither an option nor a subcommand: CLI11 would say
  // "A subcommand is required"; say what was wrong and what there is.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "catra: unknown subcommand \"%s\" (known: %s; catra --help says what each does)\n",
                   argv[1], names.c_str());
      return catra::kExitBadInput;
    }
  }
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
