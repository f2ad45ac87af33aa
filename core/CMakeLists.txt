# core: the physics and the optimisers. Depends on Eigen (and Ipopt for the co-optimisation)
# only: no JSON, no HTTP, no logging.
add_library(springtune_core
  src/model.cpp
  src/dynamics.cpp
  src/trajectory.cpp
  src/actuation.cpp
  src/indices.cpp
  src/optimal_spring.cpp
  src/stiffness_solver.cpp
)
add_library(springtune::core ALIAS springtune_core)
set_target_properties(springtune_core PROPERTIES OUTPUT_NAME springtune_core EXPORT_NAME core)
target_include_directories(springtune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(springtune_core PUBLIC Eigen3::Eigen)

install(TARGETS springtune_core EXPORT springtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
