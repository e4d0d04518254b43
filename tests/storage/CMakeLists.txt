roomcat_add_test(roomcat_storage_test
  SOURCES integrity_test.cc sqlite_test.cc stores_test.cc
  DEPS roomcat_storage)
# rosbag2's sqlite3 bags: tiny bags the test writes, round trip with export.
if(TARGET roomcat_storage_rosbag2)
  roomcat_add_test(roomcat_storage_rosbag2_test
    SOURCES rosbag2_test.cc ${PROJECT_SOURCE_DIR}/tests/core/rosbag/bag_fixtures.cc
    DEPS roomcat_storage_rosbag2 roomcat_core_sim SQLite::SQLite3 ${OpenCV_LIBS})
endif()
