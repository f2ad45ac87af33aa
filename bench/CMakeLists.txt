# Benchmark programs: they print comparable figures; they are not timed tests.
add_executable(bench_stiffness stiffness_bench.cpp)
target_link_libraries(bench_stiffness PRIVATE springtune::core)

# The co-optimisation against the plain-Python baseline (bench/baselines/scipy_optimize.py),
# which it runs through popen: it needs the source tree and a Python 3 with numpy and scipy
# (Debian's python3-scipy lives under /usr/bin/python3, not a pyenv or venv shim).
# SPRINGTUNE_PYTHON in the environment overrides the interpreter at run time.
if(EXISTS /usr/bin/python3)
  set(_springtune_bench_python /usr/bin/python3)
else()
  set(_springtune_bench_python python3)
endif()
set(SPRINGTUNE_BENCH_PYTHON ${_springtune_bench_python} CACHE STRING
    "Python 3 with numpy and scipy for bench_optimize's baseline")
add_executable(bench_optimize optimize_bench.cpp)
target_link_libraries(bench_optimize PRIVATE springtune::core nlohmann_json::nlohmann_json)
target_compile_definitions(bench_optimize PRIVATE
  SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPRINGTUNE_BENCH_PYTHON="${SPRINGTUNE_BENCH_PYTHON}")
