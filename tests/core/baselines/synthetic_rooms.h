#ifndef ROOMCAT_TESTS_CORE_BASELINES_SYNTHETIC_ROOMS_H_
#define ROOMCAT_TESTS_CORE_BASELINES_SYNTHETIC_ROOMS_H_

// Two obviously different room types for the baseline tests, simulated with
// the SPEC §3 Hokuyo model (core/sim): long narrow corridors and big square
// halls with a box of furniture. Scans come from random poses inside the
// room; the baselines are single-scan, so no tour or odometry is needed.

#include <cstdint>
#include <vector>

#include "core/categorize/trainer.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::baselines::testing {

enum class RoomShape { kCorridor, kHall };

// A room of `shape` with `scans` scans; everything drawn from `seed`.
sensor::RoomSession SimulatedRoom(RoomShape shape, std::uint64_t seed,
                                  int scans);

// A session whose every beam is a no-return (+inf), `scans` scans.
sensor::RoomSession NoReturnRoom(int scans);

// `per_shape` corridors and halls (seeds from `seed`), labelled with the
// default categories' corridor and living-room ids. `sessions` owns them.
std::vector<categorize::TrainingRoom> CorridorsAndHalls(
    int per_shape, std::uint64_t seed, int scans,
    std::vector<sensor::RoomSession>* sessions);

}  // namespace roomcat::baselines::testing

#endif  // ROOMCAT_TESTS_CORE_BASELINES_SYNTHETIC_ROOMS_H_
