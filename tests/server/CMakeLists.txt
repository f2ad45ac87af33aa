springtune_add_test(server_store_test UNIT SOURCES job_store_test.cpp LIBS springtune::server_store)
springtune_add_test(server_worker_test SOURCES worker_test.cpp
  LIBS springtune::proto springtune_worker_protocol)
target_include_directories(server_worker_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
target_compile_definitions(server_worker_test PRIVATE
  SPRINGTUNE_WORKER="$<TARGET_FILE:springtune-worker>")
add_dependencies(server_worker_test springtune-worker)
springtune_add_test(server_router_test UNIT SOURCES router_test.cpp LIBS springtune::server_router)
target_include_directories(server_router_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# The one table of error codes and statuses (error_status.hpp), walked code by code, and every
# way a dispatch is refused, through the router over a real store and hub.
springtune_add_test(server_error_status_test UNIT
  SOURCES error_status_test.cpp router_dispatch_test.cpp
  LIBS springtune::server_router)
# The encoded job documents (issue 17): cache, ETag, gzip (decoded with zlib), HEAD.
springtune_add_test(server_router_cache_test UNIT SOURCES router_cache_test.cpp
  LIBS springtune::server_router ZLIB::ZLIB)

# The real daemon over loopback, through the client library (daemon_process.hpp starts it).
springtune_add_test(server_daemon_test SOURCES daemon_test.cpp
  LIBS springtune::client springtune::proto)
target_compile_definitions(server_daemon_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>" SPRINGTUNE_CLI="$<TARGET_FILE:springtune>")
add_dependencies(server_daemon_test springtuned springtune-worker springtune)
# Faults (issue 18): kill -9 at random points under a submit load, a full disk at submit and claim.
springtune_add_test(server_daemon_fault_test SOURCES daemon_fault_test.cpp
  LIBS springtune::client springtune::proto)
target_compile_definitions(server_daemon_fault_test PRIVATE SPRINGTUNED="$<TARGET_FILE:springtuned>")
add_dependencies(server_daemon_fault_test springtuned springtune-worker)
springtune_add_test(server_http_limits_test SOURCES http_limits_test.cpp LIBS Boost::headers
  Threads::Threads ZLIB::ZLIB)
target_compile_definitions(server_http_limits_test PRIVATE SPRINGTUNED="$<TARGET_FILE:springtuned>")
add_dependencies(server_http_limits_test springtuned springtune-worker)
springtune_add_test(server_daemon_cli_test SOURCES daemon_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(server_daemon_cli_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>" SPRINGTUNE_CLI="$<TARGET_FILE:springtune>")
add_dependencies(server_daemon_cli_test springtuned springtune-worker springtune)
# The hub, and the daemon's side of a driver connection as a state machine, without sockets.
springtune_add_test(server_driver_hub_test SOURCES driver_hub_test.cpp
  driver_connection_state_test.cpp LIBS springtune::server)
target_include_directories(server_driver_hub_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# What the dashboard asks of the router and the event fan-out (issue 6), without sockets.
springtune_add_test(server_router_dashboard_test SOURCES router_dashboard_test.cpp
  LIBS springtune::server)

# The shared PostgreSQL store (issue 7) on a throwaway server (postgres_cluster.hpp, libpq):
# the contract of job_store_test.cpp runs on it too, leases here, two real daemons below.
target_link_libraries(server_store_test PRIVATE PkgConfig::LIBPQ)
springtune_add_test(server_postgres_store_test SOURCES postgres_job_store_test.cpp
  LIBS springtune::server_store PkgConfig::LIBPQ Threads::Threads)
springtune_add_test(server_postgres_daemon_test SOURCES postgres_daemon_test.cpp
  LIBS springtune::client springtune::proto PkgConfig::LIBPQ)
target_compile_definitions(server_postgres_daemon_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>")
add_dependencies(server_postgres_daemon_test springtuned springtune-worker)
# A driver's WebSocket raw against the daemon: frames, protocol breaks, the log (issue 18).
springtune_add_test(server_driver_connection_test SOURCES driver_connection_test.cpp
  LIBS Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(server_driver_connection_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>")
add_dependencies(server_driver_connection_test springtuned springtune-worker)
