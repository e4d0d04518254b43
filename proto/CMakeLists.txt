# Generated protobuf / gRPC code.
#  roomcat_proto_msgs : messages only (libprotobuf) — core may use it for
#                       ToProto/FromProto without touching gRPC.
#  roomcat_proto      : the RoomCategorizer service (gRPC), for storage,
#                       server and the client library.
set(ROOMCAT_MESSAGE_PROTOS
  sensor session lmvg vocabulary dataset dictionary training options
  vision)
set(ROOMCAT_SERVICE_PROTOS roomcat/v1/service grpc_health/v1/health)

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
