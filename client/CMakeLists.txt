# client: the springtune command line (for now `springtune solve`, in process).
add_executable(springtune
  src/main.cpp
  src/solve_command.cpp
)
target_link_libraries(springtune PRIVATE springtune::proto)
target_compile_definitions(springtune PRIVATE SPRINGTUNE_VERSION="${PROJECT_VERSION}")

install(TARGETS springtune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
