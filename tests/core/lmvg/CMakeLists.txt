# Seeded LMVG generators shared by tests and benchmarks of several areas.
if(NOT TARGET roomcat_testing_lmvg)
  add_library(roomcat_testing_lmvg ${PROJECT_SOURCE_DIR}/tests/testing/lmvg_fixtures.cc)
  roomcat_target_defaults(roomcat_testing_lmvg)
  target_link_libraries(roomcat_testing_lmvg PUBLIC roomcat_core_lmvg)
endif()

roomcat_add_test(roomcat_core_lmvg_test
  SOURCES lmvg_hash_test.cc lmvg_proto_test.cc shape_test.cc
  DEPS roomcat_core_lmvg roomcat_testing_lmvg)

roomcat_add_test(lmvg_builder_test SOURCES builder_test.cc DEPS roomcat_core_lmvg)
