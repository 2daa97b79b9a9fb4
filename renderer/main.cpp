// facefarm command line: parse into one Options struct, validate, dispatch
// (renderer/farm/command_line.h holds the options and the dispatch).
// Exit codes: 0 success, 2 bad input (one line on stderr, nothing written), 1 failure,
// 130 / 143 interrupted by SIGINT / SIGTERM (the frame in progress abandoned).
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "anim/core/input_error.h"
#include "renderer/farm/command_line.h"
#include "renderer/farm/interrupt.h"
#include "renderer/farm/malloc_tuning.h"

int main(int argc, char** argv) {
  facefarm::reexec_with_malloc_tuning(argv);
  facefarm::CommandLineOptions o;
  CLI::App app{"facefarm: figure-quality videos of facial emotions, path-traced (see README)"};
  app.set_version_flag("--version", std::string("facefarm ") + FACEFARM_VERSION);
  app.require_subcommand(1);
  facefarm::define_command_line(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "facefarm: error: " << e.what() << " (see facefarm --help)\n";
    return 2;
  }

  o.command = app.get_subcommands().front()->get_name();
  o.arguments.assign(argv, argv + argc);
  for (int i = 0; i < argc; ++i) o.job.command_line += (i ? " " : "") + std::string(argv[i]);
  if (o.command == "render" && o.scene.empty() && o.from_manifest.manifest.empty()) {
    std::cerr << "facefarm: error: render: expected a scene file or --from-manifest SHOT_DIR/manifest.json\n";
    return 2;
  }

  try {
    return facefarm::run_command(o);
  } catch (const facefarm::InputError& e) {
    std::cerr << "facefarm: error: " << e.what() << "\n";
    return 2;
  } catch (const facefarm::Interrupted& e) {
    std::cerr << "facefarm: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "facefarm: failed: " << e.what() << "\n";
    return 1;
  }
}
