# roomcat_cli_data: the `roomcat dataset ...` and `roomcat render room`
# commands (issue 3). Included from client/CMakeLists.txt, linked into roomcat.
add_library(roomcat_cli_data
  ${CMAKE_CURRENT_LIST_DIR}/dataset_command.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_room_command.cc)
roomcat_target_defaults(roomcat_cli_data)
target_link_libraries(roomcat_cli_data PUBLIC roomcat_cli_progress roomcat_core_sim roomcat_core_sensor
                      roomcat_core_common ${OpenCV_LIBS})
# `roomcat dataset import-rosbag` / `export-rosbag` (issue 26): ROS 1 bags
# from core/rosbag, rosbag2's sqlite3 storage from storage/.
if(TARGET roomcat_storage_rosbag2)
  add_library(roomcat_cli_rosbag ${CMAKE_CURRENT_LIST_DIR}/rosbag_command.cc)
  roomcat_target_defaults(roomcat_cli_rosbag)
  target_link_libraries(roomcat_cli_rosbag PUBLIC roomcat_storage_rosbag2 roomcat_core_rosbag
                        roomcat_core_sim)
  target_link_libraries(roomcat_cli_data PUBLIC roomcat_cli_rosbag)
  target_compile_definitions(roomcat_cli_data PRIVATE ROOMCAT_CLI_ROSBAG=1)
endif()
