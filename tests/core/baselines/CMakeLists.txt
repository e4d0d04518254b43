add_library(roomcat_baselines_fixtures synthetic_rooms.cc)
roomcat_target_defaults(roomcat_baselines_fixtures)
target_link_libraries(roomcat_baselines_fixtures PUBLIC roomcat_core_categorize roomcat_core_sim)

roomcat_add_test(roomcat_core_baselines_test
  SOURCES
    baselines_test.cc
    hoc_descriptor_test.cc
    scan_features_test.cc
  DEPS roomcat_core_baselines roomcat_baselines_fixtures)
