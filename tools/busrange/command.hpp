// Subcommand registration for the busrange command line.
// A cmd_*.cpp file defines a setup function that adds its subcommand to the root app
// and registers it with BUSRANGE_COMMAND(setup). Each subcommand's callback reports
// its result by throwing busrange::cli::Exit{code} (host-only code: exceptions are fine).
#pragma once

#include <CLI/CLI.hpp>

#include "tools/common/exit_code.hpp"

namespace busrange::cli {

struct Exit {
  int code;
};

using SetupFn = void (*)(CLI::App& root);

struct CommandRegistration {
  explicit CommandRegistration(SetupFn fn);
};

}  // namespace busrange::cli

#define BUSRANGE_CONCAT_INNER(a, b) a##b
#define BUSRANGE_CONCAT(a, b) BUSRANGE_CONCAT_INNER(a, b)
#define BUSRANGE_COMMAND(fn) \
  static const ::busrange::cli::CommandRegistration BUSRANGE_CONCAT(busrange_command_, __LINE__)(fn)
