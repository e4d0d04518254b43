add_library(roomcat_laser_fixtures scan_fixtures.cc)
roomcat_target_defaults(roomcat_laser_fixtures)
target_link_libraries(roomcat_laser_fixtures PUBLIC roomcat_core_laser)

roomcat_add_test(laser_layer1_test SOURCES layer1_test.cc DEPS roomcat_laser_fixtures)
roomcat_add_test(laser_vocabulary_test SOURCES vocabulary_test.cc DEPS roomcat_laser_fixtures)
roomcat_add_test(laser_local_map_test SOURCES local_map_test.cc DEPS roomcat_laser_fixtures)
roomcat_add_test(laser_pipeline_test SOURCES pipeline_test.cc DEPS roomcat_laser_fixtures)
roomcat_add_test(laser_cross_sensor_test SOURCES cross_sensor_test.cc
                 DEPS roomcat_laser_fixtures roomcat_core_matching)
