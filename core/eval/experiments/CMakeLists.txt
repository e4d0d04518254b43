# The experiments of `roomcat eval` (paper §7, SPEC §11), one file each,
# behind RunExperiment. The `baselines` experiment is compiled in when
# roomcat_core_baselines exists.
roomcat_core_library(roomcat_core_eval_experiments
  SOURCES
    baselines.cc
    dictionary.cc
    experiment.cc
    experiment_options.cc
    experiment_support.cc
    fusion.cc
    normalization.cc
    run_experiment.cc
    separability.cc
    tour_length.cc
  DEPS
    roomcat_core_eval
    roomcat_core_categorize
    roomcat_core_common
    roomcat_core_learning
    roomcat_core_lmvg
    roomcat_core_matching
    roomcat_core_sim
)
if(TARGET roomcat_core_baselines)
  target_link_libraries(roomcat_core_eval_experiments PUBLIC roomcat_core_baselines)
  target_compile_definitions(roomcat_core_eval_experiments PRIVATE ROOMCAT_EVAL_BASELINES=1)
endif()
