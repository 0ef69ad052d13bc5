// meshwright: the command line. Every subcommand lives in its own cmd_*.cpp.
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"

namespace {

// The command boundary: core APIs return errors, but allocations can still fail (a deck larger
// than memory, a size computed from hostile input) and the standard library throws for them.
// Such a failure ends the command with exit 2 and a message instead of std::terminate.
int run_guarded(const mw::cli::Command& c) {
  const std::string name = "meshwright " + c.app->get_name();
  try {
    return c.run();
  } catch (const std::bad_alloc&) {
    std::cerr << "meshwright: error: out of memory while running '" << name << "'\n";
  } catch (const std::length_error& e) {
    std::cerr << "meshwright: error: out of memory while running '" << name << "' (a size too large: " << e.what() << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "meshwright: error: '" << name << "' stopped on an unexpected error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "meshwright: error: '" << name << "' stopped on an unexpected error\n";
  }
  return mw::cli::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Meshwright: edit, check and relax finite-element shell models (LS-DYNA, OpenRadioss, Nastran, Abaqus)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "meshwright 0.1.0");
  std::vector<mw::cli::Command> commands = {
      mw::cli::add_info_command(app),
      mw::cli::add_convert_command(app),
      mw::cli::add_generate_command(app),
      mw::cli::add_check_command(app),
      mw::cli::add_relax_command(app),
      mw::cli::add_edit_command(app),
      mw::cli::add_penetration_command(app),
#if MW_HAVE_ENGINE
      mw::cli::add_render_command(app),
#endif
  };
  // "meshwright bogus": name the unknown command and list the real ones (CLI11 would only say
  // that an argument was not expected).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const mw::cli::Command& c : commands) {
      known = known || c.app->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!known) {
      std::cerr << "meshwright: error: unknown command '" << argv[1] << "'; the commands are " << names
                << " (meshwright COMMAND --help for each)\n";
      return mw::cli::kExitBadInput;
    }
  }
  // `--json` alone means stdout in every command (editor/cli/cli_json.h).
  std::vector<std::string> arguments;
  try {
    arguments = mw::cli::normalize_json_arguments(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "meshwright: error: cannot read the command line: " << e.what() << "\n";
    return mw::cli::kExitBadInput;
  }
  std::vector<char*> normalized;
  for (std::string& a : arguments) normalized.push_back(a.data());
  try {
    app.parse(static_cast<int>(normalized.size()), normalized.data());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One error style: "meshwright: error: message", the usage hint after it.
    std::cerr << "meshwright: error: " << e.what() << "\n";
    const CLI::App* sub = nullptr;
    for (const mw::cli::Command& c : commands)
      if (c.app->parsed()) sub = c.app;
    std::cerr << "run 'meshwright " << (sub ? sub->get_name() + " " : std::string()) << "--help' for the options\n";
    return mw::cli::kExitBadInput;
  } catch (const std::exception& e) {  // e.g. bad_alloc on a huge argument list
    std::cerr << "meshwright: error: cannot read the command line: " << e.what() << "\n";
    return mw::cli::kExitBadInput;
  }
  for (const mw::cli::Command& c : commands)
    if (c.app->parsed()) return run_guarded(c);
  return mw::cli::kExitBadInput;
}
