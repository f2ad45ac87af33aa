springtune_add_test(core_test
  SOURCES dynamics_test.cpp trajectory_test.cpp indices_test.cpp optimal_spring_test.cpp
          stiffness_solver_test.cpp trajectory_optimizer_test.cpp spatial_dynamics_test.cpp
          kinematics_test.cpp
  LIBS springtune::core)
