// meshwright: the command line. Every subcommand lives in its own cmd_*.cpp.
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>
#include <vector>

#include "editor/cli/cli_common.h"

namespace {

// The command boundary: core APIs return errors, but allocations can still fail (a deck larger
// than memory, a size computed from hostile input) and the standard library throws for them.
// Such a failure ends the command with exit 2 and a message instead of std::terminate.
int run_guarded(const mw::cli::Command& c) {
  const std::string name = "meshwright " + c.app->get_name();
  try {
    return c.run();
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory while running '" << name << "'\n";
  } catch (const std::length_error& e) {
    std::cerr << "error: out of memory while running '" << name << "' (a size too large: " << e.what() << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "error: '" << name << "' stopped on an unexpected error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "error: '" << name << "' stopped on an unexpected error\n";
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
#if MW_HAVE_ENGINE
      mw::cli::add_render_command(app),
#endif
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? mw::cli::kExitOk : mw::cli::kExitBadInput;
  } catch (const std::exception& e) {  // e.g. bad_alloc on a huge argument list
    std::cerr << "error: cannot read the command line: " << e.what() << "\n";
    return mw::cli::kExitBadInput;
  }
  for (const mw::cli::Command& c : commands)
    if (c.app->parsed()) return run_guarded(c);
  return mw::cli::kExitBadInput;
}
