# graspmap::base   - errors, JSON, random numbers (Eigen only)
# graspmap::object - object model: mesh, sampling, mass properties, inscribed cylinder,
#                    distance queries (CGAL, private) and cloud normals (PCL, private)
# graspmap::hand   - hand model, kinematics, IK (NLopt, private), workspaces (OctoMap, private)
# graspmap::grasp  - contacts, wrenches, force closure, epsilon (qhull, private), ICR
# graspmap::collision - whole-hand collision with the object (FCL, private)
# graspmap::map    - voxel grid, orientation sets, nearest-valid-voxel table, map file
# graspmap::io     - files, assimp/PCL loaders, YAML parsers
# graspmap::core   - all of the above
function(graspmap_library name)
  # LIGHT: in the export set of the light components (find_package(graspmap COMPONENTS ...) needs
  # only Eigen and yaml-cpp for them, cmake/graspmapConfig.cmake.in).
  cmake_parse_arguments(ARG "LIGHT" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(graspmap_${name} STATIC ${ARG_SOURCES})
  add_library(graspmap::${name} ALIAS graspmap_${name})
  set_target_properties(graspmap_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(graspmap_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:include>)
  target_compile_features(graspmap_${name} PUBLIC cxx_std_20)
  target_link_libraries(graspmap_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  graspmap_set_warnings(graspmap_${name})
  if(GRASPMAP_SANITIZE)
    # Instrumented static libraries need the sanitizer runtimes wherever they are linked, also in a
    # find_package(graspmap) consumer of an installed sanitizer build.
    target_link_options(graspmap_${name} INTERFACE -fsanitize=address,undefined)
  endif()
  if(ARG_LIGHT)
    set(_export graspmapLightTargets)
  else()
    set(_export graspmapTargets)
  endif()
  install(TARGETS graspmap_${name} EXPORT ${_export} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

include(GNUInstallDirs)

graspmap_library(base LIGHT SOURCES core/json.cpp core/files.cpp core/format.cpp core/number_list.cpp PUBLIC Eigen3::Eigen)

graspmap_library(object
  SOURCES object/mesh.cpp object/mass_properties.cpp object/sampling.cpp object/cylinder.cpp
          object/object_model.cpp object/signed_distance.cpp object/point_cloud.cpp object/neighbours.cpp
  PUBLIC graspmap::base
  PRIVATE CGAL::CGAL graspmap_pcl)

graspmap_library(hand
  SOURCES hand/hand_model.cpp hand/kinematics.cpp hand/workspace.cpp
  PUBLIC graspmap::base
  PRIVATE NLopt::nlopt graspmap_octomap)

graspmap_library(grasp
  SOURCES grasp/wrench.cpp grasp/quality.cpp grasp/qhull_epsilon.cpp grasp/hull6.cpp grasp/icr.cpp grasp/prototype.cpp grasp/support_bounds.cpp grasp/icr_contacts.cpp
  PUBLIC graspmap::object graspmap::hand
  PRIVATE Qhull::qhull_r)

# libxxhash has no CMake config on Debian 12.
find_library(GRASPMAP_XXHASH_LIBRARY NAMES xxhash REQUIRED)
find_path(GRASPMAP_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
graspmap_library(map LIGHT
  SOURCES map/nearest.cpp map/orientations.cpp map/map_file.cpp
  PUBLIC graspmap::base
  PRIVATE ${GRASPMAP_XXHASH_LIBRARY})
target_include_directories(graspmap_map SYSTEM PRIVATE ${GRASPMAP_XXHASH_INCLUDE_DIR})

# Serial arms: kinematics, Jacobian, IK with limits, reachability maps (Eigen and the map library;
# URDF files are read by io).
graspmap_library(arm LIGHT
  SOURCES arm/arm.cpp arm/reach.cpp
  PUBLIC graspmap::map
  PRIVATE Threads::Threads)

# The embeddable runtime: Eigen and the map reader only (checked below).
graspmap_library(fixture LIGHT
  SOURCES fixture/fixture.cpp
  PUBLIC graspmap::map graspmap::arm)

graspmap_library(sim LIGHT
  SOURCES sim/sim.cpp sim/study.cpp
  PUBLIC graspmap::fixture)

# Exact hand-object collision (FCL, private) with a signed-distance pre-filter.
graspmap_library(collision
  SOURCES collision/hand_collision.cpp
  PUBLIC graspmap::object graspmap::hand
  PRIVATE fcl TBB::tbb)

graspmap_library(generate
  SOURCES generate/generate.cpp generate/pose_evaluator.cpp generate/job.cpp
  PUBLIC graspmap::map graspmap::grasp graspmap::object graspmap::hand graspmap::collision
  PRIVATE TBB::tbb)
target_include_directories(graspmap_generate PRIVATE ${PROJECT_BINARY_DIR}/include)  # version.hpp (job provenance)

# The light map tools: map export/diff and replay scripts (the light `graspmap` commands: info,
# diff, export, replay, study). Map reader, runtime and yaml-cpp only (checked below).
graspmap_library(maptools LIGHT
  SOURCES io/map_export.cpp io/replay_io.cpp io/map_view.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.hpp
  PUBLIC graspmap::map graspmap::sim
  PRIVATE yaml-cpp)

# The viewer's page (lib/io/viewer/) is compiled into maptools; three.js is copied at run time
# from Debian's libjs-three (or --three-js DIR).
set(GRASPMAP_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH "three.js directory graspmap view copies from")
set(_view_inputs "kViewIndexHtml=${CMAKE_CURRENT_SOURCE_DIR}/io/viewer/index.html|kViewViewerJs=${CMAKE_CURRENT_SOURCE_DIR}/io/viewer/viewer.js")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.hpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.hpp
          "-DINPUTS=${_view_inputs}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/viewer/index.html ${CMAKE_CURRENT_SOURCE_DIR}/io/viewer/viewer.js
          ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the viewer page"
  VERBATIM)
target_include_directories(graspmap_maptools PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(graspmap_maptools PRIVATE GRASPMAP_THREE_JS_DIR="${GRASPMAP_THREE_JS_DIR}")

graspmap_library(io
  SOURCES io/object_io.cpp io/mesh_assimp.cpp io/mesh_formats.cpp io/cloud_pcl.cpp io/hand_yaml.cpp io/contacts_csv.cpp io/regions_io.cpp io/generate_config.cpp io/map_hdf5.cpp
          io/urdf.cpp
  PUBLIC graspmap::object graspmap::hand graspmap::grasp graspmap::generate graspmap::sim graspmap::maptools graspmap::arm
  PRIVATE assimp::assimp graspmap_pcl yaml-cpp HDF5::HDF5 urdfdom::urdfdom_model)

add_library(graspmap_core INTERFACE)
add_library(graspmap::core ALIAS graspmap_core)
set_target_properties(graspmap_core PROPERTIES EXPORT_NAME core)
target_link_libraries(graspmap_core INTERFACE graspmap::base graspmap::object graspmap::hand graspmap::grasp graspmap::collision graspmap::map graspmap::generate graspmap::fixture graspmap::sim graspmap::maptools graspmap::arm graspmap::io)
install(TARGETS graspmap_core graspmap_pcl EXPORT graspmapTargets)

# The fixture and the map reader must stay light enough for a robot controller: no PCL, CGAL,
# assimp, OctoMap, NLopt, qhull or TBB anywhere in their link closure.
foreach(light graspmap_fixture graspmap_sim graspmap_map graspmap_base graspmap_maptools graspmap_arm)
  get_target_property(_libs ${light} LINK_LIBRARIES)
  foreach(_l IN LISTS _libs)
    if(_l MATCHES "pcl|PCL|CGAL|assimp|octomap|nlopt|NLopt|qhull|Qhull|TBB|tbb|fcl|mujoco|physics$|grasp$|object$|hand$|collision$|generate$|io$")
      message(FATAL_ERROR "${light} must stay light (Eigen + map reader), but links ${_l}")
    endif()
  endforeach()
endforeach()

# graspmap::physics (MuJoCo): heavy, graspmap-full only (lib/physics/CMakeLists.txt).
add_subdirectory(physics)
