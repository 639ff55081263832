// Fuzzes the text decoding that exists in the library: refinement stage specs
// ("name:key=value,...", refine/stage_registry.hpp) and their option values
// (refine/option_fields.hpp, strtod/strtol and enum names), then the
// pipeline build and every built stage's validate(). The library has no JSON
// decoder (JSON is only written, by the tool). Input: specs separated by ';'.

#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/refine/stage_registry.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const cpatch::StageRegistry<double> registry = cpatch::builtin_stage_registry<double>();
  std::vector<cpatch::StageSpec> specs;
  std::size_t begin = 0;
  while (begin <= text.size() && specs.size() < 16) {
    const std::size_t end = std::min(text.find(';', begin), text.size());
    cpatch::StageSpec spec;
    std::string why;
    if (cpatch::parse_stage_spec(text.substr(begin, end - begin), &spec, &why)) {
      FUZZ_CHECK(!spec.name.empty());
      specs.push_back(std::move(spec));
    } else {
      FUZZ_CHECK(!why.empty());
    }
    begin = end + 1;
  }
  cpatch::RuntimePipeline<double> pipeline;
  std::string why;
  if (!cpatch::build_pipeline(registry, specs, &pipeline, &why)) FUZZ_CHECK(!why.empty());
  return 0;
}
