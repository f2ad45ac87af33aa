# proto: the wire format. JSON documents (task, result, error) parsed and validated into core
# types and back. Depends on springtune::core (types only) and nlohmann_json.
add_library(springtune_proto
  src/error.cpp
  src/json_reader.cpp
  src/json_text.cpp
  src/task.cpp
  src/result.cpp
  src/solve.cpp
)
add_library(springtune::proto ALIAS springtune_proto)
set_target_properties(springtune_proto PROPERTIES OUTPUT_NAME springtune_proto EXPORT_NAME proto)
target_include_directories(springtune_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(springtune_proto PUBLIC springtune::core nlohmann_json::nlohmann_json)

install(TARGETS springtune_proto EXPORT springtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
