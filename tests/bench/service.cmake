# Service benchmarks (issue 9): end-to-end session latency, sessions per
# minute, server memory per open session. Figures in RESULTS.md, "Service".
if(TARGET roomcat_server_lib)
  roomcat_add_bench(roomcat_service_bench
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/service_bench.cc
    DEPS roomcat_server_lib roomcat_client roomcat_core_sim roomcat_testing roomcat_testing_rooms)
endif()
