#pragma once
/// \file
/// The one-line messages of the simulator's validate() functions:
/// "<Type>.<field> = <value>, expected <range>".

#include <sstream>
#include <string>

namespace cpatch::sim::detail {

inline bool field_error(std::string* why, const char* type, const char* field, double value, const std::string& expected) {
  if (why) {
    std::ostringstream os;
    os.precision(6);
    os << type << "." << field << " = " << value << ", expected " << expected;
    *why = os.str();
  }
  return false;
}

inline std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace cpatch::sim::detail
