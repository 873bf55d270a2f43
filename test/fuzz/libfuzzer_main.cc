// One libFuzzer binary per target: DBHG_FUZZ_TARGET names it (test/fuzz/CMakeLists.txt).

#include <cstdio>
#include <cstdlib>

#include "test/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dbhg::fuzz::Target* target = [] {
    const dbhg::fuzz::Target* t = dbhg::fuzz::FindTarget(DBHG_FUZZ_TARGET);
    if (t == nullptr) {
      std::fprintf(stderr, "no fuzz target '%s'\n", DBHG_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  return target->run(data, size);
}
