// The cpatch command-line tool: `cpatch <subcommand> [options]`.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli_args.hpp"
#include "command_registry.hpp"

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: cpatch <command> [options]   (cpatch <command> --help for details)\n\ncommands:\n");
  for (const auto& [name, command] : cpatch::tools::command_registry()) {
    std::fprintf(out, "  %-12s %s\n", name.c_str(), command.summary.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  const auto& registry = cpatch::tools::command_registry();
  const auto it = registry.find(name);
  if (it == registry.end()) {
    std::fprintf(stderr, "cpatch: unknown command '%s' (try cpatch --help)\n", name.c_str());
    return 2;
  }
  try {
    return it->second.run(argc - 1, argv + 1);
  } catch (const cpatch::tools::UsageError& e) {
    std::fprintf(stderr, "cpatch %s: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    // Last line of defence: one clear line, never a stack trace.
    std::fprintf(stderr, "cpatch %s: %s\n", name.c_str(), e.what());
    return 1;
  }
}
