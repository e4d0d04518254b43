# client: the reusable client library (proto + gRPC only) and the roomcat CLI.
# The CLI's offline commands (dataset, render, eval) link core libraries; each
# group is built when the core areas it needs are (ROOMCAT_CORE_AREAS).
add_library(roomcat_client roomcat_client.cc)
roomcat_target_defaults(roomcat_client)
target_link_libraries(roomcat_client PUBLIC roomcat_proto roomcat_core_common gRPC::grpc++
                      PRIVATE roomcat_sha256)

add_executable(roomcat main.cc cli_commands.cc)
# The commands that talk to roomcatd, and the exit code of a failed call,
# which the offline command groups share.
add_library(roomcat_cli_server server_commands.cc)
roomcat_target_defaults(roomcat_cli_server)
target_link_libraries(roomcat_cli_server PUBLIC roomcat_client)
target_link_libraries(roomcat PRIVATE roomcat_cli_server)
# The progress bar lives in a tiny library every command group shares.
add_library(roomcat_cli_progress progress.cc)
roomcat_target_defaults(roomcat_cli_progress)
target_link_libraries(roomcat PRIVATE roomcat_cli_progress)
roomcat_target_defaults(roomcat)
target_link_libraries(roomcat PRIVATE roomcat_client)

if(TARGET roomcat_core_sim AND TARGET roomcat_core_sensor)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli_data.cmake)
  target_link_libraries(roomcat PRIVATE roomcat_cli_data)
  target_compile_definitions(roomcat PRIVATE ROOMCAT_CLI_DATA=1)
endif()
if(TARGET roomcat_core_laser AND TARGET roomcat_core_lmvg AND TARGET roomcat_core_sensor)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli_laser.cmake)
  target_link_libraries(roomcat PRIVATE roomcat_cli_laser)
  target_compile_definitions(roomcat PRIVATE ROOMCAT_CLI_LASER=1)
endif()
# --vision-model of train and eval (client/vision_model.h).
if(TARGET roomcat_core_vision)
  add_library(roomcat_cli_vision vision_model.cc)
  roomcat_target_defaults(roomcat_cli_vision)
  target_link_libraries(roomcat_cli_vision PUBLIC roomcat_core_vision roomcat_core_common)
endif()
if(TARGET roomcat_core_categorize AND TARGET roomcat_core_sim)
  add_library(roomcat_cli_model model_commands.cc)
  roomcat_target_defaults(roomcat_cli_model)
  target_link_libraries(roomcat_cli_model PUBLIC roomcat_client roomcat_cli_server roomcat_cli_progress
                        roomcat_cli_vision roomcat_core_categorize roomcat_core_sim roomcat_core_sensor)
  target_link_libraries(roomcat PRIVATE roomcat_cli_model)
  target_compile_definitions(roomcat PRIVATE ROOMCAT_CLI_MODEL=1)
endif()
if(TARGET roomcat_core_eval)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli_eval.cmake)
  target_link_libraries(roomcat PRIVATE roomcat_cli_eval)
  target_compile_definitions(roomcat PRIVATE ROOMCAT_CLI_EVAL=1)
  if(TARGET roomcat_cli_service_eval)
    target_link_libraries(roomcat PRIVATE roomcat_cli_service_eval)
    target_compile_definitions(roomcat PRIVATE ROOMCAT_CLI_SERVICE_EVAL=1)
  endif()
endif()
# `roomcat load` (issue 10): a bounded load generator; reads dataset rooms
# when the simulator's reader is built, generates laser-only rooms otherwise.
add_library(roomcat_cli_load load_command.cc)
roomcat_target_defaults(roomcat_cli_load)
target_link_libraries(roomcat_cli_load PUBLIC roomcat_client)
if(TARGET roomcat_core_sim AND TARGET roomcat_core_sensor)
  target_link_libraries(roomcat_cli_load PRIVATE roomcat_core_sim roomcat_core_sensor)
  target_compile_definitions(roomcat_cli_load PRIVATE ROOMCAT_LOAD_DATASET=1)
endif()
target_link_libraries(roomcat PRIVATE roomcat_cli_load)

# The Python client over the generated stubs (client/python/README.md).
add_subdirectory(python)

# The ROS 1 bridge node, when ROS is installed (client/ros/README.md).
if(TARGET roomcat_core_rosbag)
  add_subdirectory(ros)
endif()
