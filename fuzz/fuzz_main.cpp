// One libFuzzer executable per target: FIBERTWIN_FUZZ_TARGET names it at compile time.
#include <cstddef>
#include <cstdint>

#include "fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fibertwin::fuzz::run_one(FIBERTWIN_FUZZ_TARGET, data, size);
  return 0;
}
