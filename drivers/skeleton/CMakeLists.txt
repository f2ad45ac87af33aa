# drivers/skeleton: the example driver a real arm's driver starts from (skeleton_driver.cpp).
# Built so that it keeps compiling against the SDK; not installed: it drives no hardware.
add_executable(springtune-driver-skeleton skeleton_driver.cpp)
target_link_libraries(springtune-driver-skeleton PRIVATE springtune::driver_sdk)
