roomcat_add_test(roomcat_cli_test
  SOURCES cli_test.cc
  DEPS roomcat_core_common)
target_compile_definitions(roomcat_cli_test PRIVATE
    ROOMCATD_BIN="$<TARGET_FILE:roomcatd>"
    ROOMCAT_BIN="$<TARGET_FILE:roomcat>")
add_dependencies(roomcat_cli_test roomcatd roomcat)
roomcat_add_test(roomcat_load_command_test
  SOURCES load_command_test.cc
  DEPS roomcat_cli_load roomcat_server_lib roomcat_core_sensor)
# `roomcat eval` in process on a tiny generated dataset (issue 8).
if(TARGET roomcat_cli_eval)
  roomcat_add_test(roomcat_eval_command_test
    SOURCES eval_command_test.cc
    DEPS roomcat_cli_eval roomcat_core_sim roomcat_testing_rooms)
endif()
roomcat_add_test(roomcat_client_test
  SOURCES roomcat_client_test.cc
  DEPS roomcat_client roomcat_cli_server)
roomcat_add_test(roomcat_parse_number_test
  SOURCES parse_number_test.cc
  DEPS roomcat_core_common)
# `roomcat train` in process on a tiny generated dataset.
if(TARGET roomcat_cli_model)
  roomcat_add_test(roomcat_train_command_test
    SOURCES train_command_test.cc
    DEPS roomcat_cli_model roomcat_testing_rooms)
endif()
# `roomcat eval --experiment service`: trains per fold, serves with a real
# roomcatd on loopback, streams every test room (issue 31).
if(TARGET roomcat_cli_service_eval)
  roomcat_add_test(roomcat_service_eval_test
    SOURCES service_eval_test.cc
    DEPS roomcat_cli_service_eval roomcat_testing_rooms)
  target_compile_definitions(roomcat_service_eval_test PRIVATE
      ROOMCATD_BIN="$<TARGET_FILE:roomcatd>")
  add_dependencies(roomcat_service_eval_test roomcatd)
endif()
# `roomcat dataset import-rosbag` over ../shared/data/rosbags (skips when
# absent), the imported rooms categorized by a real roomcatd (issue 26).
if(TARGET roomcat_cli_rosbag AND TARGET roomcat_testing_rooms)
  roomcat_add_test(roomcat_rosbag_command_test
    SOURCES rosbag_command_test.cc
    DEPS roomcat_testing_rooms)
  target_compile_definitions(roomcat_rosbag_command_test PRIVATE
      ROOMCATD_BIN="$<TARGET_FILE:roomcatd>"
      ROOMCAT_BIN="$<TARGET_FILE:roomcat>")
  add_dependencies(roomcat_rosbag_command_test roomcatd roomcat)
endif()
# The ROS 1 bridge node (issue 26): skipped, saying why, without ROS.
add_subdirectory(ros)
