# Benchmark programs: they print comparable figures; they are not timed tests.
add_executable(bench_stiffness stiffness_bench.cpp)
target_link_libraries(bench_stiffness PRIVATE springtune::core)
