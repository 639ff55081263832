#include "cli_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace cpatch::tools {

bool ArgParser::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      print_help(stdout);
      return false;
    }
    if (a.rfind("--", 0) == 0) {
      std::string name = a.substr(2), value;
      const auto eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const auto it = specs_.find(name);
      if (it == specs_.end()) throw UsageError("unknown option --" + name + " (see cpatch " + command_ + " --help)");
      if (it->second.value_name.empty()) {
        if (inline_value) throw UsageError("option --" + name + " takes no value");
        values_[name] = "1";
      } else {
        if (!inline_value) {
          if (i + 1 >= argc) throw UsageError("option --" + name + " needs a value " + it->second.value_name);
          value = argv[++i];
        }
        values_[name] = value;
      }
      continue;
    }
    if (positionals_.size() >= positional_specs_.size()) throw UsageError("unexpected argument '" + a + "'");
    positionals_.push_back(a);
  }
  for (std::size_t i = positionals_.size(); i < positional_specs_.size(); ++i) {
    if (positional_specs_[i].required) throw UsageError("missing argument " + positional_specs_[i].name);
  }
  return true;
}

std::string ArgParser::get(const std::string& name) const {
  const auto v = values_.find(name);
  if (v != values_.end()) return v->second;
  const auto s = specs_.find(name);
  return s == specs_.end() ? std::string() : s->second.default_value;
}

double ArgParser::get_double(const std::string& name, double min, double max) const {
  const std::string text = get(name);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
    throw UsageError("option --" + name + " expects a number, got '" + text + "'");
  }
  if (v < min || v > max) {
    std::ostringstream os;
    os << "option --" << name << " = " << text << " is out of range [" << min << ", " << max << "]";
    throw UsageError(os.str());
  }
  return v;
}

int ArgParser::get_int(const std::string& name, int min, int max) const {
  const double v = get_double(name, min, max);
  if (v != std::floor(v)) throw UsageError("option --" + name + " expects an integer, got '" + get(name) + "'");
  return static_cast<int>(v);
}

std::uint64_t ArgParser::get_uint64(const std::string& name) const {
  const std::string text = get(name);
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  // strtoull accepts a sign and wraps "-1" around: refuse both.
  if (text.empty() || text[0] == '-' || text[0] == '+' || *end != '\0' || errno != 0) {
    throw UsageError("option --" + name + " expects a non-negative integer, got '" + text + "'");
  }
  return static_cast<std::uint64_t>(v);
}

std::vector<double> ArgParser::get_doubles(const std::string& name, std::size_t count) const {
  std::vector<double> out;
  std::stringstream ss(get(name));
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError("option --" + name + " expects " + std::to_string(count) + " comma-separated numbers, got '" +
                       get(name) + "'");
    }
    out.push_back(v);
  }
  if (out.size() != count) {
    throw UsageError("option --" + name + " expects " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(out.size()));
  }
  return out;
}

void ArgParser::print_help(std::FILE* out) const {
  std::fprintf(out, "usage: cpatch %s\n\n", synopsis_.c_str());
  for (const auto& p : positional_specs_) std::fprintf(out, "  %-24s %s\n", p.name.c_str(), p.help.c_str());
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    const std::string flag = "--" + name + (s.value_name.empty() ? "" : " " + s.value_name);
    std::fprintf(out, "  %-24s %s%s\n", flag.c_str(), s.help.c_str(),
                 s.default_value.empty() ? "" : (" (default " + s.default_value + ")").c_str());
  }
}

}  // namespace cpatch::tools
