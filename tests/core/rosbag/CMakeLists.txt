roomcat_add_test(roomcat_core_rosbag_test
  SOURCES wire_test.cc ros1_bag_test.cc room_import_test.cc bag_fixtures.cc
  DEPS roomcat_core_rosbag ${OpenCV_LIBS})
