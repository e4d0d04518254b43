# The method: plain C++ + Eigen + OpenCV + spdlog (+ protobuf messages for
# ToProto/FromProto). No gRPC, no SQLite in any target here.
add_subdirectory(common)
# ROOMCAT_CORE_AREAS is cached: a build directory configured before an area
# existed keeps the old list and silently lacks it (e.g. `roomcat eval
# --experiment baselines` then fails). Say so at configure time.
file(GLOB roomcat_core_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${roomcat_core_dirs})
  if(NOT dir STREQUAL "common" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt
     AND NOT dir IN_LIST ROOMCAT_CORE_AREAS)
    message(WARNING "core/${dir} exists but is not in ROOMCAT_CORE_AREAS "
                    "(${ROOMCAT_CORE_AREAS}); a value cached by an older checkout? "
                    "Reconfigure with -UROOMCAT_CORE_AREAS to build every area.")
  endif()
endforeach()
foreach(area ${ROOMCAT_CORE_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
