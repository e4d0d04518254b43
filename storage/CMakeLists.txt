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

# rosbag2's sqlite3 bag storage (storage/rosbag2.h), for `roomcat dataset
# import-rosbag` / `export-rosbag`; the CDR decoding is core/rosbag's.
if(TARGET roomcat_core_rosbag)
  add_library(roomcat_storage_rosbag2 rosbag2.cc)
  roomcat_target_defaults(roomcat_storage_rosbag2)
  target_link_libraries(roomcat_storage_rosbag2 PUBLIC roomcat_storage roomcat_core_rosbag)
endif()
