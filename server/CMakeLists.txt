# server: the daemon springtuned (issue 4, server/API.md): the durable job store, the pure
# router, the Beast HTTP server, the worker-process pool and the worker itself.
# Two implementations of one JobStore interface: SQLite for one daemon, PostgreSQL (libpq, Debian
# libpq-dev) for several sharing a queue (issue 7). GLOBAL: the tests' cluster helper links it too.
find_package(SQLite3 REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET GLOBAL libpq)
add_library(springtune_server_store src/sqlite_job_store.cpp src/postgres_job_store.cpp)
add_library(springtune::server_store ALIAS springtune_server_store)
target_include_directories(springtune_server_store PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(springtune_server_store PUBLIC SQLite::SQLite3 springtune::proto
  PRIVATE PkgConfig::LIBPQ Threads::Threads)

# The pure router: HTTP request -> response over the store, no sockets (router.hpp), with the
# one table of error codes and their statuses (error_status.hpp), and the
# driver registry it dispatches through (driver_hub.hpp: no sockets either), and the cache of
# encoded job documents it serves from (gzip by zlib, Debian zlib1g-dev: issue 17).
add_library(springtune_server_router src/router.cpp src/error_status.cpp src/driver_hub.cpp
  src/static_assets.cpp src/encoded_document.cpp src/job_document_cache.cpp)
add_library(springtune::server_router ALIAS springtune_server_router)
target_link_libraries(springtune_server_router PUBLIC springtune::server_store springtune::proto
  PRIVATE spdlog::spdlog Threads::Threads ZLIB::ZLIB)

# Everything with threads, sockets and processes: sessions, worker pool, events, metrics.
add_library(springtune_server
  src/driver_connection_state.cpp
  src/driver_session.cpp
  src/http_server.cpp
  src/job_events.cpp
  src/metrics.cpp
  src/worker_pool.cpp
  src/worker_process.cpp
)
# The worker's line protocol, shared by the pool (reading) and the worker (writing).
add_library(springtune_worker_protocol STATIC src/worker_protocol.cpp)
target_link_libraries(springtune_worker_protocol PUBLIC springtune::proto)
target_link_libraries(springtune_server PRIVATE springtune_worker_protocol)
add_library(springtune::server ALIAS springtune_server)
target_link_libraries(springtune_server PUBLIC springtune::server_router
  PRIVATE Boost::headers spdlog::spdlog Threads::Threads)

add_executable(springtuned src/daemon_main.cpp)
target_link_libraries(springtuned PRIVATE springtune::server Boost::headers spdlog::spdlog)
target_compile_definitions(springtuned PRIVATE SPRINGTUNE_VERSION="${PROJECT_VERSION}")
add_dependencies(springtuned springtune-worker)

# The worker process: one solve at a time, JSON lines over stdin/stdout (worker_main.cpp).
add_executable(springtune-worker src/worker_main.cpp)
target_link_libraries(springtune-worker PRIVATE springtune::proto springtune_worker_protocol
  Threads::Threads)
install(TARGETS springtuned springtune-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The dashboard (dashboard/README.md): assembled into build/server/dashboard, where springtuned
# finds it beside itself, and installed in share/springtune/dashboard. It needs the npm packages
# of dashboard/package-lock.json (`npm ci` there; scripts/setup.sh does it).
option(SPRINGTUNE_DASHBOARD "assemble and install the browser dashboard (needs npm ci)" ON)
if(SPRINGTUNE_DASHBOARD)
  set(uplot "${CMAKE_CURRENT_SOURCE_DIR}/dashboard/node_modules/uplot")
  if(NOT EXISTS "${uplot}/dist/uPlot.esm.js")
    message(FATAL_ERROR "the dashboard needs its npm packages: run `npm ci` in "
      "${CMAKE_CURRENT_SOURCE_DIR}/dashboard (scripts/setup.sh does), or configure with "
      "-DSPRINGTUNE_DASHBOARD=OFF to build without it")
  endif()
  file(GLOB_RECURSE dashboard_sources CONFIGURE_DEPENDS
    "${CMAKE_CURRENT_SOURCE_DIR}/dashboard/src/*")
  file(GLOB dashboard_examples CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*.json"
    "${PROJECT_SOURCE_DIR}/examples/robots/*.urdf")
  set(dashboard_out "${CMAKE_CURRENT_BINARY_DIR}/dashboard")
  add_custom_command(
    OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/dashboard.stamp"
    COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/dashboard/src
            -DOUT=${dashboard_out} -DUPLOT=${uplot} -DEXAMPLES=${PROJECT_SOURCE_DIR}/examples
            -P ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/assemble.cmake
    COMMAND ${CMAKE_COMMAND} -E touch "${CMAKE_CURRENT_BINARY_DIR}/dashboard.stamp"
    DEPENDS ${dashboard_sources} ${dashboard_examples}
            "${CMAKE_CURRENT_SOURCE_DIR}/dashboard/assemble.cmake"
            "${uplot}/dist/uPlot.esm.js" "${CMAKE_CURRENT_SOURCE_DIR}/dashboard/package-lock.json"
    COMMENT "Assembling the dashboard")
  add_custom_target(dashboard ALL DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/dashboard.stamp")
  add_dependencies(springtuned dashboard)
  install(DIRECTORY "${dashboard_out}/" DESTINATION "${CMAKE_INSTALL_DATADIR}/springtune/dashboard")
endif()
