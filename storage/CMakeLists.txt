# storage: the SQLite store behind interfaces. Depends on core, never on gRPC.
# Content hashes on their own: the client library checks exports with them
# without linking SQLite.
add_library(roomcat_sha256 sha256.cc)
roomcat_target_defaults(roomcat_sha256)
target_link_libraries(roomcat_sha256 PUBLIC OpenSSL::Crypto)

add_library(roomcat_storage
  dictionary_store.cc
  migrations.cc
  schema.cc
  sqlite.cc
  store_lock.cc
  training_store.cc
)
roomcat_target_defaults(roomcat_storage)
target_link_libraries(roomcat_storage PUBLIC
  roomcat_core_common roomcat_proto_msgs roomcat_sha256 SQLite::SQLite3)
