#ifndef ROOMCAT_CLIENT_DATASET_COMMAND_H_
#define ROOMCAT_CLIENT_DATASET_COMMAND_H_

#include <string>
#include <vector>

namespace roomcat::client {

// `roomcat dataset ...`: args are what follows "dataset":
//   build --preset dr-like|large|procedural --seed N --out DIR [--plans DIR]
//         [--images DIR|generated|none] [--rooms-per-category K]
//         [--scans-per-tour N] [--threads T]
//   stats DIR
//   plans [--plans DIR]       per-category counts and sizes over all r2v plans
//   import-rosbag, export-rosbag   ROS bags in and out (client/rosbag_command.h)
// Exit code 0 on success, 1 on failure, 2 on bad usage.
int RunDatasetCommand(const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_DATASET_COMMAND_H_
