// busrange: the project's command line (simulate, log, vbus, ...).
#include <cstdio>
#include <new>
#include <vector>

#include "tools/busrange/command.hpp"

namespace busrange::cli {
namespace {
std::vector<SetupFn>& registry() {
  static std::vector<SetupFn> fns;
  return fns;
}
}  // namespace

CommandRegistration::CommandRegistration(SetupFn fn) { registry().push_back(fn); }

}  // namespace busrange::cli

int main(int argc, char** argv) {
  CLI::App app{"busrange: range estimation for battery-electric transit buses"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "busrange 0.1.0");
  for (auto fn : busrange::cli::registry()) fn(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : busrange::cli::kExitUsage;
  } catch (const busrange::cli::Exit& e) {
    return busrange::cli::with_stdout_flushed(e.code);
  } catch (const std::bad_alloc&) {  // an input too large for this machine's memory: no abort
    std::fputs("busrange: out of memory (an input too large for this machine?)\n", stderr);
    return busrange::cli::with_stdout_flushed(busrange::cli::kExitIo);
  }
  return busrange::cli::with_stdout_flushed(busrange::cli::kExitOk);
}
