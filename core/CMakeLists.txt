# core: the physics and the optimisers. Depends on Eigen (and Ipopt for the co-optimisation)
# only: no JSON, no HTTP, no logging.
add_library(springtune_core
  src/model.cpp
  src/dynamics.cpp
  src/robot_model.cpp
  src/rnea.cpp
  src/kinematics.cpp
  src/trajectory.cpp
  src/actuation.cpp
  src/indices.cpp
  src/optimal_spring.cpp
  src/stiffness_solver.cpp
  src/cooptimization_objective.cpp
  src/ipopt_adapter.cpp
  src/newton_solver.cpp
  src/trajectory_optimizer.cpp
  src/waypoint_resolution.cpp
  src/trajectory_nlp.cpp
  src/harmonic_continuation.cpp
  src/trajectory_stage.cpp
  src/waypoint_kinematics.cpp
)
add_library(springtune::core ALIAS springtune_core)
set_target_properties(springtune_core PROPERTIES OUTPUT_NAME springtune_core EXPORT_NAME core)
target_include_directories(springtune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Ipopt stays private: the public headers never name it.
target_link_libraries(springtune_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT)

install(TARGETS springtune_core EXPORT springtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
