roomcat_add_test(roomcat_core_common_test
  SOURCES thread_pool_test.cc status_test.cc subprocess_test.cc
  DEPS roomcat_core_common)
