springtune_add_test(core_test UNIT
  SOURCES dynamics_test.cpp trajectory_test.cpp indices_test.cpp optimal_spring_test.cpp
          stiffness_solver_test.cpp trajectory_optimizer_test.cpp spatial_dynamics_test.cpp
          kinematics_test.cpp lanes_test.cpp
  LIBS springtune::core)

# The optimiser's private parts (core/src: the objective, the Cartesian waypoints' kinematics,
# the Newton method and the Ipopt bridge), tested directly as Pinocchio and Crocoddyl test their
# algorithms: against central differences and known optima.
springtune_add_test(core_internal_test UNIT
  SOURCES cooptimization_objective_test.cpp waypoint_kinematics_test.cpp newton_solver_test.cpp
          ipopt_adapter_test.cpp
  LIBS springtune::core)
target_include_directories(core_internal_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
