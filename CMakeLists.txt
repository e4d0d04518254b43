cmake_minimum_required(VERSION 3.25)
project(roomcat VERSION 0.1.0 LANGUAGES C CXX)

# roomcat: laser-vision room categorization as a gRPC service.
# Layering (enforced by target links): core <- storage <- server; client uses
# proto and its own client library only. A core target that links gRPC is a bug.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROOMCAT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROOMCAT_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" OFF)
# Off for users: a newer or older compiler's new warning (or a false positive
# such as GCC 12's -Wrestrict at -O3) must not break their build. CI turns it
# on (.ci/run -> deploy/test.sh).
option(ROOMCAT_WERROR "Treat warnings in our own code as errors" OFF)
# Core areas to build (all by default); a developer may narrow it while
# another area is mid-change.
set(ROOMCAT_CORE_AREAS "sensor;sim;laser;lmvg;matching;vision;learning;categorize;baselines;eval;rosbag"
    CACHE STRING "core/ areas to build besides common")
set(ROOMCAT_SANITIZE "" CACHE STRING
    "Sanitizers, comma separated: address, undefined, thread (thread excludes address)")

option(ROOMCAT_BUILD_FUZZERS
       "Build the libFuzzer targets in tests/fuzz (clang only; implies address,undefined)" OFF)
if(ROOMCAT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROOMCAT_BUILD_FUZZERS needs clang (libFuzzer); e.g. CXX=clang++-14")
  endif()
  if(NOT ROOMCAT_BUILD_TESTS)
    message(FATAL_ERROR "ROOMCAT_BUILD_FUZZERS needs ROOMCAT_BUILD_TESTS (tests/fuzz)")
  endif()
  if(NOT ROOMCAT_SANITIZE)
    set(ROOMCAT_SANITIZE "address,undefined")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(ROOMCAT_SANITIZE)
  if(ROOMCAT_SANITIZE MATCHES "thread" AND ROOMCAT_SANITIZE MATCHES "address")
    message(FATAL_ERROR "ROOMCAT_SANITIZE: 'thread' cannot be combined with 'address'")
  endif()
  add_compile_options(-fsanitize=${ROOMCAT_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ROOMCAT_SANITIZE})
  if(ROOMCAT_SANITIZE MATCHES "thread" AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # Headers must describe the libraries we link, and Debian's protobuf, gRPC
    # and libstdc++ are built without TSan. Under __SANITIZE_THREAD__,
    # protobuf's MapFieldBase grows two fields (map_field.h), so map code
    # inlined into our binary read the uninstrumented libprotobuf's objects
    # at the wrong offsets: a SEGV parsing auth.robot_tokens
    # (AuthTest.*, issue 10). Our code is still instrumented by -fsanitize.
    # ROOMCAT_TSAN tells our own code (fast_matcher.cc) what the macro no longer does.
    add_compile_options(-U__SANITIZE_THREAD__)
    add_compile_definitions(ROOMCAT_TSAN=1)
  endif()
endif()

# ---- dependencies, the way Debian 12 ships them ----
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)            # module mode (FindProtobuf)
find_package(gRPC CONFIG REQUIRED)          # gRPCConfig.cmake; elsewhere: -DCMAKE_PREFIX_PATH=<prefix>
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn ml ximgproc)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
if(ROOMCAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(ROOMCAT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Warnings as errors apply to our targets only (generated code is exempt).
# Designated initializers that leave defaulted members out are idiomatic C++20.
set(ROOMCAT_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(ROOMCAT_WERROR)
  list(APPEND ROOMCAT_WARNINGS -Werror)
endif()

# roomcat_target_defaults(<target>): warnings and include root for our own code.
function(roomcat_target_defaults target)
  target_compile_options(${target} PRIVATE ${ROOMCAT_WARNINGS})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

# roomcat_core_library(<name> SOURCES ... DEPS ...): a library in core/.
function(roomcat_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  roomcat_target_defaults(${name})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(client)

# ---- install: cmake --install build [--prefix P] (default /usr/local) ----
# P/bin/roomcatd, P/bin/roomcat, P/etc/roomcat/roomcatd.conf (the systemd
# example config), P/lib/systemd/system/roomcatd.service and
# P/share/doc/roomcat/README.md. The unit is written at install time with P's
# paths in ExecStart and Documentation, so it runs what was installed whatever
# --prefix says (deploy/systemd/roomcatd.service itself names /usr/local).
include(GNUInstallDirs)
install(TARGETS roomcatd roomcat RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES deploy/systemd/roomcatd.conf DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/roomcat)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(CODE "set(_roomcat_unit_in [[${PROJECT_SOURCE_DIR}/deploy/systemd/roomcatd.service]])
set(_roomcat_unit_out [[${PROJECT_BINARY_DIR}/install/roomcatd.service]])
set(_roomcat_dirs [[${CMAKE_INSTALL_BINDIR};${CMAKE_INSTALL_SYSCONFDIR};${CMAKE_INSTALL_DOCDIR}]])")
install(CODE [[
  list(GET _roomcat_dirs 0 _bin)
  list(GET _roomcat_dirs 1 _etc)
  list(GET _roomcat_dirs 2 _doc)
  file(READ "${_roomcat_unit_in}" _unit)
  # The source unit's paths, replaced by this prefix's; a missing one means
  # the unit changed and these lines must follow it.
  foreach(_pair
      "ExecStart=/usr/local/bin/roomcatd --config /etc/roomcat/roomcatd.conf|ExecStart=${CMAKE_INSTALL_PREFIX}/${_bin}/roomcatd --config ${CMAKE_INSTALL_PREFIX}/${_etc}/roomcat/roomcatd.conf"
      "Documentation=file:///usr/local/share/doc/roomcat/README.md|Documentation=file://${CMAKE_INSTALL_PREFIX}/${_doc}/README.md")
    string(REPLACE "|" ";" _pair "${_pair}")
    list(GET _pair 0 _from)
    list(GET _pair 1 _to)
    string(FIND "${_unit}" "${_from}" _at)
    if(_at EQUAL -1)
      message(FATAL_ERROR "roomcatd.service no longer has '${_from}': update the install rule")
    endif()
    string(REPLACE "${_from}" "${_to}" _unit "${_unit}")
  endforeach()
  file(WRITE "${_roomcat_unit_out}" "${_unit}")
  file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/lib/systemd/system" TYPE FILE
       PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ FILES "${_roomcat_unit_out}")
]])

if(ROOMCAT_BUILD_TESTS OR ROOMCAT_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
