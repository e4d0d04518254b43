roomcat_add_test(roomcat_core_eval_test
  SOURCES
    cross_validation_test.cc
    features_cache_test.cc
    folds_test.cc
    laser_variants_test.cc
    metrics_test.cc
    psi_cache_test.cc
    separability_test.cc
    summary_test.cc
  DEPS roomcat_core_eval roomcat_testing_lmvg roomcat_testing_rooms)
# RunExperiment and its options without argv (issue 30).
if(TARGET roomcat_core_eval_experiments)
  roomcat_add_test(roomcat_core_eval_experiments_test
    SOURCES
      experiments/experiment_options_test.cc
      experiments/experiment_test.cc
      experiments/run_experiment_test.cc
    DEPS roomcat_core_eval_experiments roomcat_testing_rooms)
endif()
