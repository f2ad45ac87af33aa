# server: the daemon springtuned (issue 4). So far: the durable job store, the pure router
# and the worker process; the Beast listener and the worker pool are next.
find_package(SQLite3 REQUIRED)
add_library(springtune_server_store src/sqlite_job_store.cpp)
add_library(springtune::server_store ALIAS springtune_server_store)
target_include_directories(springtune_server_store PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(springtune_server_store PUBLIC SQLite::SQLite3)

# The pure router: HTTP request -> response over the store, no sockets (router.hpp).
add_library(springtune_server_router src/router.cpp)
add_library(springtune::server_router ALIAS springtune_server_router)
target_link_libraries(springtune_server_router PUBLIC springtune::server_store springtune::proto)

# The worker process: one solve at a time, JSON lines over stdin/stdout (worker_main.cpp).
find_package(Threads REQUIRED)
add_executable(springtune-worker src/worker_main.cpp)
target_link_libraries(springtune-worker PRIVATE springtune::proto Threads::Threads)
install(TARGETS springtune-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
