// Fuzzes the PCD reading path (cpatch::pcl read_pcd: PCL's reader plus
// cpatch's field conversion) on malformed and truncated files. Any bytes
// must give a PcdStatus with a message, or a cloud whose arrays agree with
// its size; nothing may print (PCL's console is silenced inside read_pcd).

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "cpatch/pcl/pcd_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // read_pcd takes a path: one scratch file per process, rewritten per input.
  // In memory (/dev/shm) when there is one: the disk is the bottleneck.
  static const std::string path = std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm/" : "") + "cpatch_pcd_fuzz_" +
                                  std::to_string(::getpid()) + ".pcd";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  for (const bool organized : {true, false}) {
    cpatch::PcdReadOptions o;
    o.require_organized = organized;
    const cpatch::PcdReadResult r = cpatch::read_pcd(path, o);
    if (!r.ok()) {
      FUZZ_CHECK(!r.message.empty());
      FUZZ_CHECK(r.cloud.empty());
      continue;
    }
    std::string why;
    FUZZ_CHECK(r.cloud.validate(&why));
    FUZZ_CHECK(r.cloud.width >= 0 && r.cloud.height >= 0);
    if (organized) FUZZ_CHECK(r.cloud.height > 1);
    for (const auto& p : r.cloud.points) FUZZ_CHECK(p.allFinite() || p.array().isNaN().all());
  }
  std::remove(path.c_str());
  return 0;
}
