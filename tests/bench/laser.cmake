# Laser pipeline benchmarks (issue 6): sHoP layers 1–3 per scan, a 225-scan
# local map, LMVG build; and the real CARMEN registration check (an eval
# program, figures in
# docs/experiments/2026-12-13-laser-registration.md).
add_library(roomcat_bench_laser_fixtures
  ${PROJECT_SOURCE_DIR}/tests/core/laser/scan_fixtures.cc)
roomcat_target_defaults(roomcat_bench_laser_fixtures)
target_link_libraries(roomcat_bench_laser_fixtures PUBLIC roomcat_core_laser)

roomcat_add_bench(laser_bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/laser_bench.cc
  DEPS roomcat_bench_laser_fixtures roomcat_core_laser roomcat_core_lmvg)

add_executable(laser_carmen_registration_eval
  ${CMAKE_CURRENT_LIST_DIR}/../eval/laser/carmen_registration_eval.cc)
roomcat_target_defaults(laser_carmen_registration_eval)
target_link_libraries(laser_carmen_registration_eval PRIVATE roomcat_core_laser roomcat_core_sensor)
# Finds ../shared/data beside the project root (or $ROOMCAT_SHARED_DATA).
target_compile_definitions(laser_carmen_registration_eval PRIVATE
    ROOMCAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# LMVG node counts per category on a simulated dataset (needs core/sim).
if(TARGET roomcat_core_sim)
  add_executable(laser_lmvg_node_counts_eval
    ${CMAKE_CURRENT_LIST_DIR}/../eval/laser/lmvg_node_counts_eval.cc)
  roomcat_target_defaults(laser_lmvg_node_counts_eval)
  target_link_libraries(laser_lmvg_node_counts_eval PRIVATE roomcat_core_laser roomcat_core_sim
                        roomcat_core_sensor)
  target_compile_definitions(laser_lmvg_node_counts_eval PRIVATE
      ROOMCAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
