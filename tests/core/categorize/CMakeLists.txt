roomcat_add_test(roomcat_core_categorize_test
  SOURCES distribution_test.cc trainer_test.cc
  DEPS roomcat_core_categorize roomcat_core_sim)
