# The Python client (issue 26): the roomcat_client package beside the stubs
# generated from proto/ (proto/CMakeLists.txt, roomcat_python_stubs), so one
# folder, build/python, is all PYTHONPATH needs. Installed by cmake --install
# into P/${ROOMCAT_PYTHON_INSTALL_DIR} (on Debian's sys.path for P = /usr/local).
# Its test: tests/python_client.
if(NOT ROOMCAT_PYTHON_STUBS)
  message(STATUS "roomcat: no Python client: ${ROOMCAT_PYTHON_STUBS_WHY}")
  return()
endif()

set(ROOMCAT_PYTHON_CLIENT_FILES
  __init__.py _stubs.py answers.py client.py dataset.py errors.py room.py ros.py)
execute_process(COMMAND ${ROOMCAT_PYTHON} -c
                  "import sys; print(f'lib/python3.{sys.version_info.minor}/dist-packages')"
                OUTPUT_VARIABLE _py_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(ROOMCAT_PYTHON_INSTALL_DIR "${_py_site}" CACHE STRING
    "Where cmake --install puts the Python stubs and roomcat_client, under the prefix (lib/python3/dist-packages for --prefix /usr)")

set(_pkg_out ${ROOMCAT_PYTHON_STUBS_DIR}/roomcat_client)
set(_copied)
foreach(f ${ROOMCAT_PYTHON_CLIENT_FILES})
  add_custom_command(
    OUTPUT ${_pkg_out}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/roomcat_client/${f} ${_pkg_out}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/roomcat_client/${f}
    COMMENT "roomcat_client/${f} -> ${_pkg_out}")
  list(APPEND _copied ${_pkg_out}/${f})
endforeach()
add_custom_target(roomcat_python ALL DEPENDS ${_copied})
add_dependencies(roomcat_python roomcat_python_stubs)

include(GNUInstallDirs)
install(DIRECTORY ${ROOMCAT_PYTHON_STUBS_DIR}/ DESTINATION ${ROOMCAT_PYTHON_INSTALL_DIR}
        OPTIONAL FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(PROGRAMS examples/categorize_room.py DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
