# Benchmark programs: they print comparable figures; they are not timed tests.
add_executable(bench_stiffness stiffness_bench.cpp)
target_link_libraries(bench_stiffness PRIVATE springtune::core)

# The co-optimisation against the Python baselines (bench/baselines/sympy_optimize.py with
# exact gradients, scipy_optimize.py with finite differences), which it runs through popen, and
# every optimize example through the task parser: it needs the source tree and a Python 3 with
# numpy, scipy and sympy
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
target_link_libraries(bench_optimize PRIVATE springtune::proto nlohmann_json::nlohmann_json)
target_compile_definitions(bench_optimize PRIVATE
  SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPRINGTUNE_BENCH_PYTHON="${SPRINGTUNE_BENCH_PYTHON}")

# The daemon end to end (issue 4): starts the real springtuned through the integration tests'
# helper (tests/server/daemon_process.hpp, which needs SPRINGTUNED) and drives it with the
# client library and wrk (Debian package `wrk`, looked for at SPRINGTUNE_WRK when it runs).
set(SPRINGTUNE_WRK /usr/bin/wrk CACHE FILEPATH "wrk for bench_daemon's part (a)")
add_executable(bench_daemon daemon_bench.cpp)
target_link_libraries(bench_daemon PRIVATE springtune::client nlohmann_json::nlohmann_json)
target_include_directories(bench_daemon PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_compile_definitions(bench_daemon PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>"
  SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPRINGTUNE_WRK="${SPRINGTUNE_WRK}")
add_dependencies(bench_daemon springtuned springtune-worker)

# Robots from URDF beside the planar arm (issue 13): reads the examples through proto.
add_executable(bench_robot robot_bench.cpp)
target_link_libraries(bench_robot PRIVATE springtune::proto)
target_compile_definitions(bench_robot PRIVATE SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The daemon's reads beside nginx (issue 17): springtuned and Debian's nginx (`nginx-light`,
# looked for at SPRINGTUNE_NGINX when it runs) serving the same bytes, wrk as the load.
set(SPRINGTUNE_NGINX /usr/sbin/nginx CACHE FILEPATH "nginx for bench_reads")
add_executable(bench_reads reads_bench.cpp)
target_link_libraries(bench_reads PRIVATE springtune::client nlohmann_json::nlohmann_json
  Boost::headers Threads::Threads)
target_include_directories(bench_reads PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_compile_definitions(bench_reads PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>"
  SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPRINGTUNE_WRK="${SPRINGTUNE_WRK}"
  SPRINGTUNE_NGINX="${SPRINGTUNE_NGINX}")
add_dependencies(bench_reads springtuned springtune-worker)
