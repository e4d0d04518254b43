# Google Benchmark programs. Figures go in RESULTS.md beside this file, with
# the command and the machine. Never asserted in tests.

# roomcat_add_bench(<name> SOURCES ... DEPS ...)
function(roomcat_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  roomcat_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()

# One fragment per area so areas do not edit each other's lines.
foreach(area common sensor sim laser lmvg matching vision learning categorize baselines eval service)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake OPTIONAL)
endforeach()
