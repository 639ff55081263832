#pragma once
// A small, strict command-line parser for the cpatch subcommands: every
// option is declared, unknown options and bad values are errors with one
// clear line, and --help prints the declared options.

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpatch::tools {

/// Thrown for bad command lines; main() turns it into one line on stderr and exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  ArgParser(std::string command, std::string synopsis) : command_(std::move(command)), synopsis_(std::move(synopsis)) {}

  /// Declares `--name VALUE` (or a flag when `value_name` is empty).
  ArgParser& option(const std::string& name, const std::string& value_name, const std::string& help,
                    const std::string& default_value = "") {
    specs_[name] = Spec{value_name, help, default_value};
    order_.push_back(name);
    return *this;
  }
  ArgParser& positional(const std::string& name, const std::string& help, bool required) {
    positional_specs_.push_back({name, help, required});
    return *this;
  }

  /// Parses argv (argv[0] = command). Returns false when --help was printed.
  bool parse(int argc, char** argv);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name) const;
  std::optional<std::string> positional_value(std::size_t i) const {
    return i < positionals_.size() ? std::optional<std::string>(positionals_[i]) : std::nullopt;
  }
  /// A declared numeric option; UsageError names the option, the value and the range.
  double get_double(const std::string& name, double min, double max) const;
  int get_int(const std::string& name, int min, int max) const;
  /// A declared non-negative integer option of the full 64-bit range (seeds).
  std::uint64_t get_uint64(const std::string& name) const;
  /// A comma-separated list of exactly `count` numbers.
  std::vector<double> get_doubles(const std::string& name, std::size_t count) const;

  void print_help(std::FILE* out) const;

 private:
  struct Spec {
    std::string value_name, help, default_value;
  };
  struct PositionalSpec {
    std::string name, help;
    bool required;
  };
  std::string command_, synopsis_;
  std::map<std::string, Spec> specs_;
  std::vector<std::string> order_;
  std::vector<PositionalSpec> positional_specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
};

}  // namespace cpatch::tools
