# server: roomcatd. Depends on storage and core; the only place (with the
# client library) that links gRPC.
add_library(roomcat_server_lib
  admission.cc
  auth.cc
  config.cc
  dictionary_handlers.cc
  dictionary_registry.cc
  fair_queue.cc
  follower.cc
  memory_trimmer.cc
  metrics.cc
  reflection_v1.cc
  server.cc
  service_impl.cc
  session_handler.cc
  training_handlers.cc
)
roomcat_target_defaults(roomcat_server_lib)
target_compile_definitions(roomcat_server_lib PUBLIC
    ROOMCAT_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(roomcat_server_lib PUBLIC
  roomcat_proto
  roomcat_client
  roomcat_storage
  roomcat_core_categorize
  roomcat_core_common
  gRPC::grpc++
  gRPC::grpc++_reflection
  PRIVATE prometheus-cpp::pull
)

add_executable(roomcatd main.cc)
roomcat_target_defaults(roomcatd)
target_link_libraries(roomcatd PRIVATE roomcat_server_lib)
