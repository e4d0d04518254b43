# Fuzzing (issue 10). For each target below:
#  - roomcat_fuzz_replay_<t>_test (always, with the tests): replays the
#    checked-in inputs of corpus/<t>/ (seeds and former crashes) through the
#    target's entry point;
#  - roomcat_fuzz_<t> (ROOMCAT_BUILD_FUZZERS=ON, clang): the libFuzzer binary;
#    deploy/fuzz.sh runs each for a fixed time.
# Regression tests for the bugs fuzzing found live in fuzz_regression_test.cc.

set(_carmen_reader_deps roomcat_core_sensor)
set(_r2v_reader_deps roomcat_core_sim)
set(_config_parser_deps roomcat_server_lib)
set(_image_intake_deps roomcat_core_vision)
set(_session_stream_deps roomcat_server_lib roomcat_client roomcat_core_categorize roomcat_core_sim)

foreach(t carmen_reader r2v_reader config_parser image_intake session_stream)
  roomcat_add_test(roomcat_fuzz_replay_${t}_test
    SOURCES ${t}_fuzzer.cc fuzz_replay_test.cc
    DEPS ${_${t}_deps})
  target_compile_definitions(roomcat_fuzz_replay_${t}_test PRIVATE
      ROOMCAT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}")
  if(ROOMCAT_BUILD_FUZZERS)
    add_executable(roomcat_fuzz_${t} ${t}_fuzzer.cc)
    roomcat_target_defaults(roomcat_fuzz_${t})
    target_compile_options(roomcat_fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(roomcat_fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(roomcat_fuzz_${t} PRIVATE ${_${t}_deps})
  endif()
endforeach()
