# roomcat_cli_eval: `roomcat eval` (issue 8): its flags and printing; the
# experiments are core/eval/experiments. Included from client/CMakeLists.txt
# when roomcat_core_eval exists.
add_library(roomcat_cli_eval ${CMAKE_CURRENT_LIST_DIR}/eval_command.cc
            ${CMAKE_CURRENT_LIST_DIR}/eval_summary_command.cc)
roomcat_target_defaults(roomcat_cli_eval)
target_link_libraries(roomcat_cli_eval PUBLIC roomcat_cli_progress roomcat_cli_vision
                      roomcat_core_eval_experiments roomcat_core_eval roomcat_core_common)
# `roomcat eval --experiment service` (issue 31): trains per fold, serves with
# a real roomcatd on loopback, streams through the client library.
if(TARGET roomcat_cli_model)
  add_library(roomcat_cli_service_eval ${CMAKE_CURRENT_LIST_DIR}/service_eval.cc)
  roomcat_target_defaults(roomcat_cli_service_eval)
  target_link_libraries(roomcat_cli_service_eval PUBLIC roomcat_client roomcat_cli_server
                        roomcat_cli_progress roomcat_cli_vision roomcat_core_eval
                        roomcat_core_categorize roomcat_core_sim roomcat_core_sensor)
endif()
