// libFuzzer target: the CARMEN log reader (core/sensor/carmen.h) on arbitrary
// bytes (plain text or gzip). Besides not crashing, every record it returns
// must pass the validation the service applies (a reader that hands out an
// inconsistent scan would crash the pipeline later).

#include <cstdint>
#include <cstdlib>

#include "core/sensor/carmen.h"
#include "tests/fuzz/fuzz_temp_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roomcat::sensor;
  const auto& path = roomcat::fuzz::WriteFuzzInput(data, size, ".log");
  for (bool skip_unknown : {true, false}) {
    CarmenReaderOptions options;
    options.skip_unknown_messages = skip_unknown;
    auto reader = CarmenReader::Open(path, options);
    if (!reader.ok()) return 0;
    CarmenRecord record;
    for (int n = 0; n < 100000; ++n) {
      auto more = (*reader)->Next(&record);
      if (!more.ok() || !*more) break;
      const roomcat::Status s = record.kind == CarmenRecord::Kind::kLaser
                                    ? ValidateLaserScan(record.laser.scan)
                                    : ValidateOdometry(record.odometry.odometry);
      if (!s.ok()) std::abort();  // the reader returned a record it should have refused
    }
  }
  (void)SummarizeCarmenLog(path);
  return 0;
}
