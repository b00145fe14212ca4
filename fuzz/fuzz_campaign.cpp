// libFuzzer target: the campaign parser (sweep/campaign.hpp) on arbitrary text. ConfigError is the expected
// refusal; anything else escaping, a crash, hang or sanitizer report is a finding. Grids are capped by the
// fuzzer's -max_len (a 4 KiB file cannot ask for more than a few million cases' worth of lists).
#include "sweep/campaign.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const rubble::sweep::Campaign c = rubble::sweep::campaign_parse(text, "fuzz.yaml");
    for (const auto& k : c.cases) (void)rubble::sweep::case_yaml(k);
  } catch (const rubble::ConfigError&) {
  }
  return 0;
}
