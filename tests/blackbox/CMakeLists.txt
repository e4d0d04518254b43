# The black-box suite (issue 24): Python unittest against real roomcatd
# processes on loopback, through stubs generated from proto/ (see
# proto/CMakeLists.txt and README.md here). Two ctest entries, so the
# findings of issue 24 are visible at a glance:
#   blackbox                  README's bad-input table, kill -9 matrix,
#                             health, overload
#   blackbox_issue24_findings the issue's specific findings
# ctest does not build: build roomcatd, roomcat and roomcat_python_stubs
# first (`cmake --build build` builds all three).
set(ROOMCAT_BLACKBOX_TIMEOUT 900 CACHE STRING "Seconds the black-box suite may run under ctest")


if(NOT ROOMCAT_PYTHON_STUBS)
  foreach(name blackbox blackbox_issue24_findings)
    add_test(NAME ${name}
             COMMAND sh -c "echo 'SKIP: no Python stubs: ${ROOMCAT_PYTHON_STUBS_WHY}'; exit 77")
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
  return()
endif()

set(_bb_env
  ROOMCAT_BLACKBOX_STUBS=${ROOMCAT_PYTHON_STUBS_DIR}
  ROOMCATD=$<TARGET_FILE:roomcatd>
  ROOMCAT_CLI=$<TARGET_FILE:roomcat>
  PYTHONDONTWRITEBYTECODE=1)

add_test(NAME blackbox
         COMMAND ${ROOMCAT_PYTHON} -m unittest -v test_bad_input test_kill9 test_health test_overload
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME blackbox_issue24_findings
         COMMAND ${ROOMCAT_PYTHON} -m unittest -v test_issue24_findings test_issue24_more test_issue25
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(blackbox blackbox_issue24_findings PROPERTIES
  ENVIRONMENT "${_bb_env}" TIMEOUT ${ROOMCAT_BLACKBOX_TIMEOUT} LABELS blackbox)
