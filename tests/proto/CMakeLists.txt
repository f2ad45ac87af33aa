# proto: the task parser (valid and invalid documents), the result document, the OpenAPI
# document, the arm-driver protocol, and the real springtune binary run on the examples.
springtune_add_test(proto_task_test UNIT
  SOURCES task_valid_test.cpp task_invalid_test.cpp task_robustness_test.cpp
  LIBS springtune::proto)

springtune_add_test(proto_result_test UNIT
  SOURCES result_document_test.cpp solve_time_limit_test.cpp list_fields_test.cpp
    result_reader_test.cpp
  LIBS springtune::proto)

springtune_add_test(proto_openapi_test UNIT
  SOURCES openapi_test.cpp
  LIBS springtune::proto)

springtune_add_test(cli_solve_test
  SOURCES cli_solve_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_solve_test PRIVATE SPRINGTUNE_CLI="$<TARGET_FILE:springtune>")
add_dependencies(cli_solve_test springtune)

springtune_add_test(proto_driver_protocol_test UNIT
  SOURCES driver_protocol_test.cpp safe_dispatch_test.cpp dispatch_request_test.cpp
  LIBS springtune::proto)

springtune_add_test(proto_urdf_test UNIT
  SOURCES urdf_robot_test.cpp
  LIBS springtune::proto)
target_compile_definitions(proto_urdf_test PRIVATE
  SPRINGTUNE_ROBOTS_DIR="${CMAKE_SOURCE_DIR}/examples/robots")

# Every optimize example solved to its checked-in objective (issue 14).
springtune_add_test(proto_optimize_examples_test UNIT
  SOURCES optimize_examples_test.cpp
  LIBS springtune::proto)
