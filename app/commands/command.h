#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <string>

namespace skeltrack {

// Runs a command body, turning every exception into a one-line message on
// `err` and a non-zero exit code: the CLI never dies with an uncaught throw.
int RunGuarded(const std::string& command, std::ostream& err,
               const std::function<int()>& body);

// Each subcommand of `skeltrack` has an Add*Command(app, exit_code) that
// registers it with CLI11; its callback stores the exit code. The Run*
// functions behind them are the library the tests call directly.
using AddCommandFn = void (*)(CLI::App& app, int* exit_code);

}  // namespace skeltrack
