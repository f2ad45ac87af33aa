# drivers/sdk: the library a real arm's driver links to talk to springtuned (issue 5, README.md
# of drivers/): the connection, auth, heartbeats, reconnect with back-off and the message
# checks, around the Arm hooks (arm.hpp). Depends on springtune::proto for the protocol only.
# Beast and Asio are header-only here and stay out of the public headers (the session is
# behind an interface in src/), so a driver program needs no Boost headers of its own.
add_library(springtune_driver_sdk
  src/arm.cpp
  src/dispatch_check.cpp
  src/driver_client.cpp
  src/driver_event.cpp
  src/driver_options.cpp
  src/driver_protocol_state.cpp
  src/driver_session.cpp
  src/event_log.cpp
  src/message_check.cpp
  src/reconnect_backoff.cpp
  src/server_url.cpp
  src/telemetry_batcher.cpp
)
add_library(springtune::driver_sdk ALIAS springtune_driver_sdk)
set_target_properties(springtune_driver_sdk PROPERTIES OUTPUT_NAME springtune_driver_sdk
                      EXPORT_NAME driver_sdk)
target_include_directories(springtune_driver_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(springtune_driver_sdk
  PUBLIC springtune::proto Threads::Threads
  PRIVATE springtune::server_url Boost::headers)
# Installed for a lab's own arm driver: find_package(springtune) -> springtune::driver_sdk.
install(TARGETS springtune_driver_sdk EXPORT springtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
