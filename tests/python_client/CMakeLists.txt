# python_client: roomcat_client against real roomcatd processes, sharing the
# black-box suite's servers and fixture (tests/blackbox/blackbox.py). ctest
# does not build: build roomcatd, roomcat and roomcat_python first. Skips
# (77, saying why) without the stubs, grpcio or numpy (python3-numpy).
set(ROOMCAT_PYTHON_CLIENT_TIMEOUT 600 CACHE STRING "Seconds the python_client test may run under ctest")

if(NOT ROOMCAT_PYTHON_STUBS)
  add_test(NAME python_client
           COMMAND sh -c "echo 'SKIP: no Python stubs: ${ROOMCAT_PYTHON_STUBS_WHY}'; exit 77")
else()
  add_test(NAME python_client
           COMMAND ${ROOMCAT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_python_client.py)
  set_tests_properties(python_client PROPERTIES
    ENVIRONMENT "ROOMCAT_BLACKBOX_STUBS=${ROOMCAT_PYTHON_STUBS_DIR};ROOMCAT_BLACKBOX_DIR=${PROJECT_SOURCE_DIR}/tests/blackbox;ROOMCATD=$<TARGET_FILE:roomcatd>;ROOMCAT_CLI=$<TARGET_FILE:roomcat>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT ${ROOMCAT_PYTHON_CLIENT_TIMEOUT} LABELS python)
endif()
set_tests_properties(python_client PROPERTIES SKIP_RETURN_CODE 77)
