# server: the daemon springtuned (issue 4, server/API.md): the durable job store, the pure
# router, the Beast HTTP server, the worker-process pool and the worker itself.
find_package(SQLite3 REQUIRED)
add_library(springtune_server_store src/sqlite_job_store.cpp)
add_library(springtune::server_store ALIAS springtune_server_store)
target_include_directories(springtune_server_store PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(springtune_server_store PUBLIC SQLite::SQLite3)

# The pure router: HTTP request -> response over the store, no sockets (router.hpp), and the
# driver registry it dispatches through (driver_hub.hpp: no sockets either).
add_library(springtune_server_router src/router.cpp src/driver_hub.cpp)
add_library(springtune::server_router ALIAS springtune_server_router)
target_link_libraries(springtune_server_router PUBLIC springtune::server_store springtune::proto
  PRIVATE spdlog::spdlog Threads::Threads)

# Everything with threads, sockets and processes: sessions, worker pool, events, metrics.
add_library(springtune_server
  src/driver_session.cpp
  src/http_server.cpp
  src/job_events.cpp
  src/metrics.cpp
  src/worker_pool.cpp
  src/worker_process.cpp
)
add_library(springtune::server ALIAS springtune_server)
target_link_libraries(springtune_server PUBLIC springtune::server_router
  PRIVATE Boost::headers spdlog::spdlog Threads::Threads)

add_executable(springtuned src/daemon_main.cpp)
target_link_libraries(springtuned PRIVATE springtune::server Boost::headers spdlog::spdlog)
target_compile_definitions(springtuned PRIVATE SPRINGTUNE_VERSION="${PROJECT_VERSION}")
add_dependencies(springtuned springtune-worker)

# The worker process: one solve at a time, JSON lines over stdin/stdout (worker_main.cpp).
add_executable(springtune-worker src/worker_main.cpp)
target_link_libraries(springtune-worker PRIVATE springtune::proto Threads::Threads)
install(TARGETS springtuned springtune-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
