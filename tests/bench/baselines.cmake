# Baselines (issue 8): the accuracy check program (figures in
# docs/experiments/2026-12-13-baselines.md).
if(TARGET roomcat_core_baselines AND TARGET roomcat_core_sim)
  add_executable(baselines_eval ${CMAKE_CURRENT_LIST_DIR}/../eval/baselines/baselines_eval.cc)
  roomcat_target_defaults(baselines_eval)
  target_link_libraries(baselines_eval PRIVATE roomcat_core_baselines roomcat_core_sim)
endif()
