# Builds consumer.c and consumer.cpp against an installed parahaptic (find_package), once with
# the shared and once with the static library. The install test configures it with
# -DCMAKE_PREFIX_PATH=<the temporary prefix>.
cmake_minimum_required(VERSION 3.16)
project(parahaptic_consumer C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(parahaptic 0.1 REQUIRED)
add_executable(consumer_c consumer.c)
target_link_libraries(consumer_c PRIVATE parahaptic::parahaptic)
add_executable(consumer_cpp consumer.cpp)
target_link_libraries(consumer_cpp PRIVATE parahaptic::parahaptic)
add_executable(consumer_c_static consumer.c)
target_link_libraries(consumer_c_static PRIVATE parahaptic::parahaptic_static)
add_executable(consumer_cpp_static consumer.cpp)
target_link_libraries(consumer_cpp_static PRIVATE parahaptic::parahaptic_static)
