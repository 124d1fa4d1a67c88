cmake_minimum_required(VERSION 3.25)
project(consumer_fixture CXX)
# A controller that embeds the runtime: the fixture component must not need PCL, CGAL, assimp,
# OctoMap, NLopt, qhull, TBB, FCL or MPI (package_test.sh disables finding them).
find_package(graspmap REQUIRED COMPONENTS fixture sim)
add_executable(c main.cpp)
target_link_libraries(c PRIVATE graspmap::fixture graspmap::sim)
