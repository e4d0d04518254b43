roomcat_add_test(roomcat_server_test
  SOURCES admission_test.cc auth_test.cc fair_queue_test.cc reflection_test.cc config_test.cc dictionary_rpc_test.cc follower_test.cc metrics_test.cc
          memory_trimmer_test.cc server_test.cc
          session_test.cc tcp_blackhole.cc tls_test.cc
  DEPS roomcat_server_lib roomcat_client roomcat_core_sim roomcat_testing_rooms OpenSSL::Crypto)
# The options proto's documented defaults, ApplyDefaults and the core structs
# agree (issue 30).
roomcat_add_test(roomcat_options_defaults_test
  SOURCES options_defaults_test.cc
  DEPS roomcat_server_lib)
