// libFuzzer target: the r2v floor-plan reader (core/sim/floor_plan.h) and the
// room extraction that consumes its plans (core/sim/room_extraction.h).

#include <cstdint>

#include "core/sim/floor_plan.h"
#include "core/sim/room_extraction.h"
#include "tests/fuzz/fuzz_temp_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roomcat::sim;
  const auto& path = roomcat::fuzz::WriteFuzzInput(data, size, ".txt");
  auto plan = ParseR2vPlan(path);
  if (!plan.ok()) return 0;
  (void)PlanBounds(*plan);
  (void)ExtractRooms(*plan);
  return 0;
}
