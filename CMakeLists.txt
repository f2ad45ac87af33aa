cmake_minimum_required(VERSION 3.22)
project(springtune VERSION 0.1.0 LANGUAGES CXX)

# Everything comes from Debian 12 packages (README: the setup command installs them).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPRINGTUNE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SPRINGTUNE_BUILD_BENCH "Build the benchmark programs" ON)
option(SPRINGTUNE_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
if(SPRINGTUNE_WERROR)
  add_compile_options(-Werror)
endif()
include(cmake/sanitize.cmake)

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(nlohmann_json 3.11 REQUIRED)
# The daemon and the client: Beast and Asio are header-only in Debian's default Boost 1.74.
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# The daemon's gzip of job documents (issue 17) and its tests' gunzip: Debian zlib1g-dev.
find_package(ZLIB REQUIRED)

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(drivers)

if(SPRINGTUNE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SPRINGTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The libraries as a CMake package: find_package(springtune) -> springtune::core, ::proto,
# ::client (the C++ client of the daemon) and ::driver_sdk (what an arm's driver links).
include(CMakePackageConfigHelpers)
install(EXPORT springtuneTargets NAMESPACE springtune::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/springtune)
configure_package_config_file(cmake/springtuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/springtuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/springtune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/springtuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/springtuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/springtuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/springtune)
