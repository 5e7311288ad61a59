#pragma once

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <string>
#include <variant>

#include "core/util/option_registry.h"

namespace skeltrack {

// Adds every field of a stage's OptionRegistry as --name to a CLI11 command,
// with its meaning, unit, range and default in --help, writing into
// `options` (which must outlive the parse). The one list the CLI, config
// files and GUI panels share (STYLE.md rule 6).
template <typename Options>
void AddRegistryOptions(CLI::App* app, const OptionRegistry<Options>& registry,
                        Options* options, const std::string& group) {
  for (const auto& field : registry.fields) {
    const std::string flag = "--" + field.name;
    if (auto* d = std::get_if<double Options::*>(&field.member)) {
      app->add_option(flag, options->*(*d),
                      fmt::format("{} ({}; [{}, {}])", field.help,
                                  field.unit.empty() ? "unitless" : field.unit, field.min,
                                  field.max))
          ->check(CLI::Range(field.min, field.max))
          ->default_str(fmt::format("{}", options->*(*d)))
          ->group(group);
    } else if (auto* i = std::get_if<int Options::*>(&field.member)) {
      app->add_option(
             flag, options->*(*i),
             fmt::format("{} ({}; [{}, {}])", field.help,
                         field.unit.empty() ? "unitless" : field.unit,
                         static_cast<int>(field.min), static_cast<int>(field.max)))
          ->check(CLI::Range(static_cast<int>(field.min), static_cast<int>(field.max)))
          ->default_str(fmt::format("{}", options->*(*i)))
          ->group(group);
    } else if (auto* b = std::get_if<bool Options::*>(&field.member)) {
      app->add_option(flag, options->*(*b), field.help + " (true or false)")
          ->default_str(options->*(*b) ? "true" : "false")
          ->group(group);
    }
  }
}

}  // namespace skeltrack
