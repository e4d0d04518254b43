# roomcat_ros_bridge (client/ros): its message conversion, and the end to end
# test of issue 26 item 3 (roscore, rosbag play, the bridge, roomcatd).
# Without ROS both skip (77) and say why.
if(NOT TARGET roomcat_ros_bridge)
  set(_why "${ROOMCAT_ROS_WHY}")
  if(NOT _why)
    set(_why "core/rosbag is not among ROOMCAT_CORE_AREAS")
  endif()
  foreach(name roomcat_ros_conversion_test roomcat_ros_visit_streamer_test ros_bridge_e2e)
    add_test(NAME ${name}
             COMMAND sh -c "echo 'SKIP: roomcat_ros_bridge not built: ${_why} (deploy/install-deps.sh --ros)'; exit 77")
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS ros)
  endforeach()
  return()
endif()

roomcat_add_test(roomcat_ros_conversion_test
  SOURCES ros_conversion_test.cc
  DEPS roomcat_ros_conversion PkgConfig::ROOMCAT_ROS)
roomcat_ros_cxx17(roomcat_ros_conversion_test)

add_executable(roomcat_ros_bridge_probe bridge_probe.cc)
roomcat_target_defaults(roomcat_ros_bridge_probe)
roomcat_ros_cxx17(roomcat_ros_bridge_probe)
target_link_libraries(roomcat_ros_bridge_probe PRIVATE roomcat_msgs_cpp)
add_dependencies(roomcat_ros_bridge_probe roomcat_msgs_generate)
add_executable(roomcat_categorize_reference categorize_reference.cc)
roomcat_target_defaults(roomcat_categorize_reference)
target_link_libraries(roomcat_categorize_reference PRIVATE roomcat_client roomcat_core_sim
                      roomcat_core_sensor)

set(ROOMCAT_ROS_E2E_TIMEOUT 1500 CACHE STRING "Seconds the ROS end-to-end test may run under ctest")
add_test(NAME ros_bridge_e2e
         COMMAND ${ROOMCAT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bridge_e2e_test.py
                 $<TARGET_FILE:roomcatd> $<TARGET_FILE:roomcat> $<TARGET_FILE:roomcat_ros_bridge>
                 $<TARGET_FILE:roomcat_ros_bridge_probe> $<TARGET_FILE:roomcat_categorize_reference>)
set_tests_properties(ros_bridge_e2e PROPERTIES SKIP_RETURN_CODE 77 LABELS ros
                     TIMEOUT ${ROOMCAT_ROS_E2E_TIMEOUT})
roomcat_add_test(roomcat_ros_visit_streamer_test
  SOURCES visit_streamer_test.cc
  DEPS roomcat_ros_streamer)
