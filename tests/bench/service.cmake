# Service benchmarks (issue 9): end-to-end session latency, sessions per
# minute, server memory per open session. Figures in RESULTS.md, "Service".
# It builds its rooms with the tests' fixture, so only with the tests
# (deploy/demo.sh configures the build dir the tests use with them off).
if(TARGET roomcat_server_lib AND TARGET roomcat_testing_rooms)
  roomcat_add_bench(roomcat_service_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/service_bench.cc
    DEPS roomcat_server_lib roomcat_client roomcat_core_sim roomcat_testing roomcat_testing_rooms)
endif()
