# client: the C++ client library of springtuned's HTTP API (springtune::client, client.hpp) and
# the springtune command line: `solve` in this process, the daemon commands over the library.

# Beast and Asio are header-only here and stay out of the public headers (pimpl), so a user of
# the library includes nlohmann_json only (the installed package finds Boost for the link).
add_library(springtune_client
  src/base_url.cpp
  src/client.cpp
  src/client_error.cpp
  src/http_connection.cpp
  src/sse.cpp
)
add_library(springtune::client ALIAS springtune_client)
set_target_properties(springtune_client PROPERTIES OUTPUT_NAME springtune_client EXPORT_NAME client)
target_include_directories(springtune_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(springtune_client
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE springtune::server_url Boost::headers Threads::Threads)
# Installed for a lab's own C++ client: find_package(springtune) -> springtune::client.
install(TARGETS springtune_client EXPORT springtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The commands, as a library so that tests/client can run them without a process; main.cpp
# only dispatches.
add_library(springtune_cli STATIC
  src/solve_command.cpp
  src/remote_commands.cpp
  src/progress_display.cpp
  src/output_format.cpp
)
target_include_directories(springtune_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(springtune_cli PUBLIC springtune::proto springtune::client Threads::Threads)

add_executable(springtune src/main.cpp)
target_link_libraries(springtune PRIVATE springtune_cli)
target_compile_definitions(springtune PRIVATE SPRINGTUNE_VERSION="${PROJECT_VERSION}")

install(TARGETS springtune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
