// A libFuzzer-compatible main for compilers without libFuzzer (g++): replays
// every file given (directories are read file by file, in sorted order), then
// runs -runs=N deterministic mutations of those inputs (seeded by -seed=N)
// until -max_total_time=S seconds have passed. No coverage feedback: this
// keeps the corpus and its neighbourhood exercised in every CI build, the
// clang build does the real fuzzing.
//
// Usage: <target> [-runs=N] [-seed=N] [-max_total_time=S] [-max_len=N] <file|dir>...
// On a crash (a signal, or a sanitizer's report) the input being run is
// written to ./crash-standalone (like libFuzzer's crash-<sha1>) before the
// process dies.

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);
extern "C" __attribute__((weak)) void __sanitizer_set_death_callback(void (*callback)(void));

namespace {

using Bytes = std::vector<std::uint8_t>;

struct Args {
  long long runs = 0;
  std::uint64_t seed = 1;
  double max_seconds = 0;  // 0: no limit
  std::size_t max_len = 4096;
  std::vector<std::string> paths;
};

bool flag(const char* arg, const char* name, std::string* value) {
  const std::size_t n = std::strlen(name);
  if (std::strncmp(arg, name, n) != 0 || arg[n] != '=') return false;
  *value = arg + n + 1;
  return true;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string v;
    if (flag(argv[i], "-runs", &v)) a.runs = std::atoll(v.c_str());
    else if (flag(argv[i], "-seed", &v)) a.seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (flag(argv[i], "-max_total_time", &v)) a.max_seconds = std::atof(v.c_str());
    else if (flag(argv[i], "-max_len", &v)) a.max_len = std::strtoull(v.c_str(), nullptr, 10);
    else if (argv[i][0] == '-') std::fprintf(stderr, "standalone driver: ignoring flag %s\n", argv[i]);
    else a.paths.emplace_back(argv[i]);
  }
  return a;
}

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::filesystem::path> input_files(const std::vector<std::string>& paths) {
  std::vector<std::filesystem::path> files;
  for (const auto& p : paths) {
    if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> dir;
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file()) dir.push_back(e.path());
      std::sort(dir.begin(), dir.end());
      files.insert(files.end(), dir.begin(), dir.end());
    } else {
      files.emplace_back(p);
    }
  }
  return files;
}

struct Rng {  // SplitMix64: deterministic on every platform
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
};

// Byte patterns that matter to the decoders: float NaN/Inf/huge/tiny/denormal
// (little-endian), ASCII digits and separators.
const std::uint32_t kInterestingWords[] = {0x7fc00000u, 0x7f800000u, 0xff800000u, 0x7f7fffffu, 0x00000001u,
                                           0x00800000u, 0x80000000u, 0x3f800000u, 0xbf800000u, 0x4e6e6b28u,
                                           0xffffffffu, 0x00000000u, 0x0000ffffu, 0x7fffffffu};
const char kInterestingChars[] = "0123456789-+.eE \n\t:=,nNaIifFx";

void mutate_once(Bytes& b, const std::vector<Bytes>& corpus, Rng& rng, std::size_t max_len) {
  switch (rng.below(8)) {
    case 0:  // flip a bit
      if (!b.empty()) b[rng.below(b.size())] ^= static_cast<std::uint8_t>(1u << rng.below(8));
      break;
    case 1:  // random byte
      if (!b.empty()) b[rng.below(b.size())] = static_cast<std::uint8_t>(rng.next());
      break;
    case 2: {  // interesting 32-bit word at a random (often aligned) offset
      if (b.size() < 4) break;
      std::size_t at = rng.below(b.size() - 3);
      if (rng.below(2)) at &= ~std::size_t(3);
      const std::uint32_t w = kInterestingWords[rng.below(std::size(kInterestingWords))];
      std::memcpy(b.data() + at, &w, 4);
      break;
    }
    case 3:  // interesting character
      if (!b.empty()) b[rng.below(b.size())] = static_cast<std::uint8_t>(kInterestingChars[rng.below(sizeof kInterestingChars - 1)]);
      break;
    case 4:  // erase a range (truncation when it reaches the end)
      if (!b.empty()) {
        const std::size_t at = rng.below(b.size());
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
                b.begin() + static_cast<std::ptrdiff_t>(std::min(b.size(), at + 1 + rng.below(16))));
      }
      break;
    case 5:  // duplicate a range
      if (!b.empty() && b.size() < max_len) {
        const std::size_t at = rng.below(b.size());
        const std::size_t n = std::min(b.size() - at, 1 + rng.below(32));
        Bytes piece(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(rng.below(b.size() + 1)), piece.begin(), piece.end());
      }
      break;
    case 6:  // truncate
      b.resize(rng.below(b.size() + 1));
      break;
    default: {  // splice with another corpus input
      const Bytes& o = corpus[rng.below(corpus.size())];
      if (o.empty()) break;
      const std::size_t cut = rng.below(b.size() + 1), from = rng.below(o.size());
      b.resize(cut);
      b.insert(b.end(), o.begin() + static_cast<std::ptrdiff_t>(from), o.end());
      break;
    }
  }
  if (b.size() > max_len) b.resize(max_len);
}

// The input being run, for the crash handlers (async-signal-safe writes only).
const std::uint8_t* g_current = nullptr;
std::size_t g_current_size = 0;

void save_current_input() {
  if (!g_current) return;
  const int fd = ::open("crash-standalone", O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_current_size) {
    const ssize_t w = ::write(fd, g_current + done, g_current_size - done);
    if (w <= 0) break;
    done += static_cast<std::size_t>(w);
  }
  ::close(fd);
  static const char msg[] = "standalone driver: crashing input written to ./crash-standalone\n";
  (void)!::write(2, msg, sizeof msg - 1);
}

extern "C" void on_fatal_signal(int sig) {
  save_current_input();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_crash_handlers() {
  // Under a sanitizer its own SEGV/BUS/FPE handlers print the report (stack,
  // address) and then call the death callback: replacing them would lose the
  // report. abort() (FUZZ_CHECK) is not the sanitizer's by default.
  if (__sanitizer_set_death_callback) {
    __sanitizer_set_death_callback(save_current_input);
    std::signal(SIGABRT, on_fatal_signal);
    return;
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, on_fatal_signal);
}

void run(const Bytes& b) {
  // A copy of exactly the input's size, so ASan sees reads past its end.
  std::uint8_t* copy = static_cast<std::uint8_t*>(std::malloc(b.empty() ? 1 : b.size()));
  if (!b.empty()) std::memcpy(copy, b.data(), b.size());
  g_current = copy;
  g_current_size = b.size();
  LLVMFuzzerTestOneInput(copy, b.size());
  g_current = nullptr;
  std::free(copy);
}

}  // namespace

int main(int argc, char** argv) {
  install_crash_handlers();
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  const Args a = parse(argc, argv);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  std::vector<Bytes> corpus;
  for (const auto& f : input_files(a.paths)) corpus.push_back(read_file(f));
  for (const Bytes& b : corpus) run(b);
  const long long replayed = static_cast<long long>(corpus.size());
  if (corpus.empty()) corpus.emplace_back();

  Rng rng{a.seed};
  long long mutated = 0;
  for (; mutated < a.runs; ++mutated) {
    if (a.max_seconds > 0 && elapsed() > a.max_seconds) break;
    Bytes b = corpus[rng.below(corpus.size())];
    const std::size_t steps = 1 + rng.below(4);
    for (std::size_t k = 0; k < steps; ++k) mutate_once(b, corpus, rng, a.max_len);
    run(b);
  }
  std::printf("standalone driver: %lld corpus inputs replayed, %lld mutations run (seed %llu) in %.1f s\n", replayed,
              mutated, static_cast<unsigned long long>(a.seed), elapsed());
  return 0;
}
