# drivers: the arm side of the lab's loop. For now the physics of the simulated arm
# (springtune-sim-arm): the elastic arm integrated for real under a motor position controller,
# measuring the indices, the current and the tracking at steady state. Depends on
# springtune::core; springtune::proto only for sim_arm_document (a task + result document ->
# the simulated arm), the one place the drivers read the wire format.
add_library(springtune_sim_arm
  src/sim_arm_model.cpp
  src/arm_reference.cpp
  src/arm_plant.cpp
  src/motor_controller.cpp
  src/sim_arm_options.cpp
  src/closed_loop.cpp
  src/sim_arm.cpp
  src/sim_arm_document.cpp
)
add_library(springtune::sim_arm ALIAS springtune_sim_arm)
set_target_properties(springtune_sim_arm PROPERTIES OUTPUT_NAME springtune_sim_arm
                      EXPORT_NAME sim_arm)
target_include_directories(springtune_sim_arm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(springtune_sim_arm PUBLIC springtune::core springtune::proto)

# The driver SDK a real arm's driver links (springtune::driver_sdk), and the skeleton driver to
# start from (springtune-driver-skeleton, not installed).
add_subdirectory(sdk)
add_subdirectory(skeleton)

# springtune-sim-arm: the SDK around the simulated arm (sim/sim_arm_main.cpp).
add_executable(springtune-sim-arm sim/sim_arm_main.cpp)
target_link_libraries(springtune-sim-arm PRIVATE springtune::sim_arm springtune::driver_sdk)
target_compile_definitions(springtune-sim-arm PRIVATE SPRINGTUNE_VERSION="${PROJECT_VERSION}")
install(TARGETS springtune-sim-arm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
