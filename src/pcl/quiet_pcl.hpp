#pragma once
// Private to cpatch's PCL components: silences PCL's console for the lifetime
// of the guard, because the library never prints.

#include <pcl/console/print.h>

namespace cpatch::detail {

class QuietPcl {
 public:
  QuietPcl() : previous_(pcl::console::getVerbosityLevel()) { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

}  // namespace cpatch::detail
