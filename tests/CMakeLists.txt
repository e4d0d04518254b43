include(GoogleTest)

# ctest's --timeout does not override a TIMEOUT property, so a slow build (a
# sanitizer makes each Session fixture retrain take minutes) raises this.
set(ROOMCAT_TEST_TIMEOUT 600 CACHE STRING "Seconds each discovered test may run under ctest")

# roomcat_add_test(<name> SOURCES ... DEPS ...): a GoogleTest program whose
# tests ctest discovers one by one.
function(roomcat_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  roomcat_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} roomcat_testing GTest::gtest GTest::gmock
                        GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${ROOMCAT_TEST_TIMEOUT})
endfunction()

if(ROOMCAT_BUILD_TESTS)
  add_library(roomcat_testing testing/shared_data.cc testing/subprocess.cc testing/temp_dir.cc
              testing/tiny_cnn.cc)
  roomcat_target_defaults(roomcat_testing)
  target_compile_definitions(roomcat_testing PRIVATE
      ROOMCAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ROOMCAT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(roomcat_testing PUBLIC roomcat_core_common GTest::gtest)
  if(TARGET roomcat_core_categorize AND TARGET roomcat_core_sim)
    add_library(roomcat_testing_rooms testing/procedural_rooms.cc)
    roomcat_target_defaults(roomcat_testing_rooms)
    target_link_libraries(roomcat_testing_rooms PUBLIC roomcat_core_categorize roomcat_core_sim)
  endif()

  set(_test_dirs core/common)
  foreach(area ${ROOMCAT_CORE_AREAS})
    list(APPEND _test_dirs core/${area})
  endforeach()
  # fuzz: regression tests of fuzz findings; the fuzz targets with ROOMCAT_BUILD_FUZZERS.
  foreach(dir ${_test_dirs} storage server client fuzz blackbox python_client)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()

  # Repository and packaging checks (issue 30), plain scripts: no absolute
  # path of the developers' machine in tracked files (77: not a git checkout),
  # and cmake --install into a temporary prefix gives a runnable roomcatd.
  add_test(NAME repo_machine_paths
           COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/check-paths.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(repo_machine_paths PROPERTIES SKIP_RETURN_CODE 77)
  add_test(NAME repo_machine_paths_self_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/check-paths.sh --self-test)
  # Every relative Markdown link of a tracked .md file names a tracked file
  # (and, into a page, one of its headings).
  add_test(NAME repo_markdown_links
           COMMAND ${ROOMCAT_PYTHON} ${PROJECT_SOURCE_DIR}/deploy/check-links.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(repo_markdown_links PROPERTIES SKIP_RETURN_CODE 77)
  add_test(NAME repo_markdown_links_self_test
           COMMAND ${ROOMCAT_PYTHON} ${PROJECT_SOURCE_DIR}/deploy/check-links.py --self-test)
  # The Kubernetes manifests render (kubectl kustomize) and run what
  # deploy/compose.yaml runs: image, config files, probes (77: no kubectl).
  add_test(NAME deploy_k8s_manifests
           COMMAND ${ROOMCAT_PYTHON} ${PROJECT_SOURCE_DIR}/deploy/check-k8s.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(deploy_k8s_manifests PROPERTIES SKIP_RETURN_CODE 77)
  add_test(NAME install_prefix
           COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/check-install.sh ${PROJECT_BINARY_DIR})
endif()

if(ROOMCAT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
