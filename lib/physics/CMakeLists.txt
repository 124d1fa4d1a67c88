# graspmap::physics - physics check of stored grasps (MuJoCo 2.2, private). Heavy: used by
# graspmap-full and the tests only, never by the light targets; not installed or exported (a
# find_package(graspmap) consumer would otherwise need MuJoCo).
find_package(mujoco 2.2 REQUIRED CONFIG)
add_library(graspmap_physics STATIC decomposition.cpp convex_pieces.cpp mjcf.cpp grasp_check.cpp robustness.cpp
                                     results_rows.cpp)
add_library(graspmap::physics ALIAS graspmap_physics)
target_include_directories(graspmap_physics PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_features(graspmap_physics PUBLIC cxx_std_20)
target_link_libraries(graspmap_physics PUBLIC graspmap::object graspmap::hand graspmap::map PRIVATE mujoco::mujoco Qhull::qhull_r Threads::Threads)
graspmap_set_warnings(graspmap_physics)
