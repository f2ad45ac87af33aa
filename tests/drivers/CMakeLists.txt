# drivers: the simulated arm against the predictions of the solver (the examples solved
# in-process), the step halving, the paper's Table IV ordering, the imperfections, the
# options' checks, and the plant against the core's inverse dynamics.
springtune_add_test(drivers_sim_arm_test UNIT
  SOURCES arm_plant_test.cpp sim_arm_prediction_test.cpp sim_arm_table4_test.cpp
          sim_arm_imperfections_test.cpp sim_arm_options_test.cpp
  LIBS springtune::sim_arm)

# drivers/sdk: the driver SDK against a fake daemon over loopback (sdk_fake_daemon.hpp, a Beast
# WebSocket server on 127.0.0.1:0), and its checks, options, back-off and batching without one;
# its protocol state machine (a private header of the SDK) with messages alone.
springtune_add_test(drivers_sdk_test
  SOURCES sdk_client_test.cpp sdk_fake_daemon.cpp sdk_dispatch_check_test.cpp
          sdk_options_test.cpp driver_protocol_state_test.cpp
  LIBS springtune::driver_sdk Boost::headers Threads::Threads)
target_include_directories(drivers_sdk_test PRIVATE ${PROJECT_SOURCE_DIR}/drivers/sdk/src)

# The loop end to end: the real springtuned, springtune-sim-arm and the client over loopback.
springtune_add_test(drivers_e2e_test SOURCES driver_e2e_test.cpp LIBS springtune::client springtune::proto)
target_include_directories(drivers_e2e_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_compile_definitions(drivers_e2e_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>" SPRINGTUNE_SIM_ARM="$<TARGET_FILE:springtune-sim-arm>")
add_dependencies(drivers_e2e_test springtuned springtune-worker springtune-sim-arm)

# The lab's loop made safe and complete (issue 15): model refusals, Table IV from one job,
# limits, the springs a run set, telemetry references, the task read back.
springtune_add_test(drivers_lab_loop_test SOURCES lab_loop_e2e_test.cpp
  LIBS springtune::client springtune::proto)
target_include_directories(drivers_lab_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_compile_definitions(drivers_lab_loop_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>" SPRINGTUNE_SIM_ARM="$<TARGET_FILE:springtune-sim-arm>")
add_dependencies(drivers_lab_loop_test springtuned springtune-worker springtune-sim-arm)

# The CLI's arm commands (drivers, dispatch, execution) against the real daemon and sim arm.
springtune_add_test(drivers_cli_dispatch_test SOURCES cli_dispatch_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(drivers_cli_dispatch_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_compile_definitions(drivers_cli_dispatch_test PRIVATE SPRINGTUNED="$<TARGET_FILE:springtuned>"
  SPRINGTUNE_SIM_ARM="$<TARGET_FILE:springtune-sim-arm>" SPRINGTUNE_CLI="$<TARGET_FILE:springtune>")
add_dependencies(drivers_cli_dispatch_test springtuned springtune-worker springtune-sim-arm
  springtune)
