#pragma once
// The cpatch tool's subcommands register themselves here, one per
// command_<name>.cpp, so adding a subcommand touches no other file.

#include <functional>
#include <map>
#include <string>

namespace cpatch::tools {

/// Runs a subcommand with its own arguments (argv[0] is the subcommand name);
/// returns the process exit code.
using CommandMain = int (*)(int argc, char** argv);

struct Command {
  std::string summary;  ///< one line for `cpatch --help`
  CommandMain run;
};

inline std::map<std::string, Command>& command_registry() {
  static std::map<std::string, Command> registry;
  return registry;
}

/// `const RegisterCommand kNameCommand{"name", "summary", &run_name};` in an
/// anonymous namespace; the variable names differ so that a unity build
/// (one translation unit per target) still compiles.
struct RegisterCommand {
  RegisterCommand(const char* name, const char* summary, CommandMain run) {
    command_registry()[name] = Command{summary, run};
  }
};

}  // namespace cpatch::tools
