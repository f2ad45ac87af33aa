springtune_add_test(server_store_test SOURCES job_store_test.cpp LIBS springtune::server_store)
springtune_add_test(server_worker_test SOURCES worker_test.cpp LIBS springtune::proto)
target_compile_definitions(server_worker_test PRIVATE
  SPRINGTUNE_WORKER="$<TARGET_FILE:springtune-worker>")
add_dependencies(server_worker_test springtune-worker)
springtune_add_test(server_router_test SOURCES router_test.cpp LIBS springtune::server_router)
