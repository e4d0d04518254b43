# Generated protobuf / gRPC code.
#  roomcat_proto_msgs : messages only (libprotobuf) — core may use it for
#                       ToProto/FromProto without touching gRPC.
#  roomcat_proto      : the RoomCategorizer service (gRPC), for storage,
#                       server and the client library.
set(ROOMCAT_MESSAGE_PROTOS
  sensor session lmvg vocabulary dataset dictionary training options
  vision recording)
set(ROOMCAT_SERVICE_PROTOS roomcat/v1/service grpc_health/v1/health grpc_reflection/v1/reflection)

set(_proto_root ${CMAKE_CURRENT_SOURCE_DIR})
set(_gen ${CMAKE_CURRENT_BINARY_DIR})
get_target_property(_grpc_cpp_plugin gRPC::grpc_cpp_plugin LOCATION)

set(_msg_srcs)
foreach(name ${ROOMCAT_MESSAGE_PROTOS})
  set(_p ${_proto_root}/roomcat/v1/${name}.proto)
  if(NOT EXISTS ${_p})
    continue()
  endif()
  add_custom_command(
    OUTPUT ${_gen}/roomcat/v1/${name}.pb.cc ${_gen}/roomcat/v1/${name}.pb.h
    COMMAND protobuf::protoc --cpp_out=${_gen} -I ${_proto_root} ${_p}
    DEPENDS ${_p} protobuf::protoc
    COMMENT "protoc roomcat/v1/${name}.proto")
  list(APPEND _msg_srcs ${_gen}/roomcat/v1/${name}.pb.cc)
endforeach()

add_library(roomcat_proto_msgs ${_msg_srcs})
target_include_directories(roomcat_proto_msgs PUBLIC ${_gen})
target_link_libraries(roomcat_proto_msgs PUBLIC protobuf::libprotobuf)

set(_svc_srcs)
foreach(name ${ROOMCAT_SERVICE_PROTOS})
  set(_p ${_proto_root}/${name}.proto)
  add_custom_command(
    OUTPUT ${_gen}/${name}.pb.cc ${_gen}/${name}.pb.h
           ${_gen}/${name}.grpc.pb.cc ${_gen}/${name}.grpc.pb.h
    COMMAND protobuf::protoc --cpp_out=${_gen} --grpc_out=${_gen}
            --plugin=protoc-gen-grpc=${_grpc_cpp_plugin} -I ${_proto_root} ${_p}
    DEPENDS ${_p} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "protoc+grpc ${name}.proto")
  list(APPEND _svc_srcs ${_gen}/${name}.pb.cc ${_gen}/${name}.grpc.pb.cc)
endforeach()

add_library(roomcat_proto ${_svc_srcs})
target_include_directories(roomcat_proto PUBLIC ${_gen})
target_link_libraries(roomcat_proto PUBLIC roomcat_proto_msgs gRPC::grpc++)

# Python stubs of every proto under proto/ (messages and gRPC services), for
# Python clients and tests/blackbox. Generated into ${ROOMCAT_PYTHON_STUBS_DIR}
# only when Debian's Python has grpcio and protobuf (python3-grpcio,
# python3-protobuf) and grpc_python_plugin is installed; otherwise
# ROOMCAT_PYTHON_STUBS is OFF and the black-box test skips, saying why.
# Debian's interpreter is named explicitly: the python3 first on PATH may be
# another one, without Debian's modules.
set(ROOMCAT_PYTHON "/usr/bin/python3" CACHE FILEPATH
    "Python 3 with grpcio and protobuf (Debian's) for the Python stubs and tests/blackbox")
find_program(ROOMCAT_GRPC_PYTHON_PLUGIN grpc_python_plugin)
set(ROOMCAT_PYTHON_STUBS OFF)
set(ROOMCAT_PYTHON_STUBS_WHY "")
if(NOT EXISTS ${ROOMCAT_PYTHON})
  set(ROOMCAT_PYTHON_STUBS_WHY "${ROOMCAT_PYTHON} not found")
elseif(NOT ROOMCAT_GRPC_PYTHON_PLUGIN)
  set(ROOMCAT_PYTHON_STUBS_WHY "grpc_python_plugin not found (Debian: protobuf-compiler-grpc)")
else()
  execute_process(COMMAND ${ROOMCAT_PYTHON} -c "import grpc, google.protobuf"
                  RESULT_VARIABLE _py_rc OUTPUT_QUIET ERROR_QUIET)
  if(_py_rc EQUAL 0)
    set(ROOMCAT_PYTHON_STUBS ON)
  else()
    set(ROOMCAT_PYTHON_STUBS_WHY
        "${ROOMCAT_PYTHON} cannot import grpc and google.protobuf (Debian: python3-grpcio python3-protobuf)")
  endif()
endif()
set(ROOMCAT_PYTHON_STUBS ${ROOMCAT_PYTHON_STUBS} PARENT_SCOPE)
set(ROOMCAT_PYTHON_STUBS_WHY "${ROOMCAT_PYTHON_STUBS_WHY}" PARENT_SCOPE)
set(ROOMCAT_PYTHON_STUBS_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)

if(ROOMCAT_PYTHON_STUBS)
  set(_py_out ${PROJECT_BINARY_DIR}/python)
  file(GLOB_RECURSE _all_protos CONFIGURE_DEPENDS RELATIVE ${_proto_root} ${_proto_root}/*.proto)
  set(_py_files)
  foreach(rel ${_all_protos})
    string(REGEX REPLACE "\\.proto$" "" _stem ${rel})
    list(APPEND _py_files ${_py_out}/${_stem}_pb2.py ${_py_out}/${_stem}_pb2_grpc.py)
  endforeach()
  list(TRANSFORM _all_protos PREPEND ${_proto_root}/ OUTPUT_VARIABLE _all_proto_paths)
  add_custom_command(
    OUTPUT ${_py_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_py_out}
    COMMAND protobuf::protoc -I ${_proto_root} --python_out=${_py_out}
            --grpc_python_out=${_py_out}
            --plugin=protoc-gen-grpc_python=${ROOMCAT_GRPC_PYTHON_PLUGIN}
            ${_all_proto_paths}
    DEPENDS ${_all_proto_paths} protobuf::protoc
    COMMENT "protoc --python_out --grpc_python_out (${_py_out})")
  add_custom_target(roomcat_python_stubs ALL DEPENDS ${_py_files})
else()
  message(STATUS "roomcat: no Python stubs: ${ROOMCAT_PYTHON_STUBS_WHY}")
endif()
