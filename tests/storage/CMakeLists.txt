roomcat_add_test(roomcat_storage_test
  SOURCES integrity_test.cc sqlite_test.cc stores_test.cc
  DEPS roomcat_storage)
