// skeltrack: the command-line front end. Every subcommand is a function of
// app/commands, which the tests call directly.
#include <glog/logging.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands/commands.h"
#include "app/version.h"

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;  // warnings and errors only, unless --verbose

  CLI::App app{
      "skeltrack: skeleton-based optical motion capture.\n"
      "Turns 2-D marker centroids from calibrated cameras into labelled 3-D "
      "trajectories and a fitted skeleton."};
  app.set_version_flag("--version", std::string("skeltrack ") + skeltrack::kVersion);
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log progress details to stderr");
  app.parse_complete_callback([&] {
    if (verbose) FLAGS_minloglevel = 0;
  });

  int exit_code = 0;
  for (skeltrack::AddCommandFn add : skeltrack::AllCommands()) add(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}
