#ifndef ROOMCAT_CLIENT_ROSBAG_COMMAND_H_
#define ROOMCAT_CLIENT_ROSBAG_COMMAND_H_

#include <string>
#include <vector>

namespace roomcat::client {

// `roomcat dataset import-rosbag BAG... --out DIR [options]`: one room per
// bag (ROS 1 V2.0 or rosbag2 sqlite3) into a new dataset folder.
// `roomcat dataset export-rosbag ROOM_DIR|DATASET_DIR... --out BAG
// [--format ros2|ros1]`: rooms as bags.
// args are what follows the subcommand. Exit 0 / 1 (failure) / 2 (usage).
int RunImportRosbag(const std::vector<std::string>& args);
int RunExportRosbag(const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_ROSBAG_COMMAND_H_
