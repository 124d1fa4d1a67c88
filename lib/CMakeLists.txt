# The modules and the arrows between them: docs/ARCHITECTURE.md. The checks at the end of this file
# keep the light modules light and io off the generator and the runtime.
# graspmap::core   - errors, JSON, files, number formats and lists, geometry (Eigen only)
# graspmap::object - object model: mesh, sampling, mass properties, inscribed cylinder,
#                    distance queries (CGAL, private) and cloud normals (PCL, private)
# graspmap::hand   - hand model, kinematics, IK (NLopt, private), workspaces (OctoMap, private)
# graspmap::grasp  - contacts, wrenches, force closure, epsilon (qhull, private), ICR
# graspmap::collision - whole-hand collision with the object (FCL, private)
# graspmap::generate - map generation, generate jobs and their configuration text (yaml-cpp, private)
# graspmap::map    - voxel grid, orientation sets, nearest-valid-voxel table, map file
# graspmap::arm    - serial arms: kinematics, IK, reachability maps
# graspmap::fixture, graspmap::sim - the runtime: virtual fixture, simulated operator, study
# graspmap::maptools - light map exports, diff, viewer page and replay scripts
# graspmap::io     - the models' files: meshes and clouds (assimp, PCL I/O), hand YAML, contact CSV,
#                    regions, URDF arms; the HDF5 map export (libhdf5)
# graspmap::all    - all of the above (graspmap::base: the old name of graspmap::core, kept as an alias)
# graspmap::physics - physics check of stored grasps (MuJoCo, private; lib/physics): heavy, not in the
#                    umbrella, not installed; graspmap-full and the tests link it by name
function(graspmap_library name)
  # LIGHT: in the export set of the light components (find_package(graspmap COMPONENTS ...) needs
  # only Eigen and yaml-cpp for them, cmake/graspmapConfig.cmake.in).
  # HEADERS: the library's public headers, relative to include/graspmap (default: every .hpp of
  # include/graspmap/<name>/), installed with it (a HEADERS file set): the install ships the headers of
  # the exported targets only. PackageConfig.FindPackageFromInstallTree checks that every header of
  # include/graspmap but physics/ belongs to one and compiles on its own.
  cmake_parse_arguments(ARG "LIGHT" "" "SOURCES;PUBLIC;PRIVATE;HEADERS" ${ARGN})
  if(GRASPMAP_LIGHT_ONLY AND NOT ARG_LIGHT)
    return()  # a heavy library: not in a light-only build (top CMakeLists.txt)
  endif()
  add_library(graspmap_${name} STATIC ${ARG_SOURCES})
  if(NOT ARG_HEADERS)
    file(GLOB ARG_HEADERS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include/graspmap
         ${PROJECT_SOURCE_DIR}/include/graspmap/${name}/*.hpp)
  endif()
  list(TRANSFORM ARG_HEADERS PREPEND ${PROJECT_SOURCE_DIR}/include/graspmap/)
  target_sources(graspmap_${name} PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include FILES ${ARG_HEADERS})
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
  install(TARGETS graspmap_${name} EXPORT ${_export} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

graspmap_library(core LIGHT SOURCES core/distance_transform.cpp core/json.cpp core/files.cpp core/format.cpp core/number_list.cpp core/require.cpp core/progress.cpp core/shard.cpp PUBLIC Eigen3::Eigen)
# graspmap/version.hpp (configured from version.hpp.in, top CMakeLists.txt) is installed with core.
install(FILES ${PROJECT_BINARY_DIR}/include/graspmap/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/graspmap)

graspmap_library(object
  SOURCES object/mesh.cpp object/mass_properties.cpp object/sampling.cpp object/cylinder.cpp
          object/object_model.cpp object/signed_distance.cpp object/point_cloud.cpp object/neighbours.cpp
  PUBLIC graspmap::core
  PRIVATE CGAL::CGAL graspmap_pcl)

graspmap_library(hand
  SOURCES hand/hand_model.cpp hand/kinematics.cpp hand/reach_bound.cpp hand/workspace.cpp
  PUBLIC graspmap::core
  PRIVATE NLopt::nlopt graspmap_octomap)

graspmap_library(grasp
  SOURCES grasp/wrench.cpp grasp/quality.cpp grasp/quality_search.cpp grasp/qhull_epsilon.cpp grasp/hull6.cpp grasp/icr.cpp grasp/prototype.cpp grasp/support_bounds.cpp grasp/icr_contacts.cpp grasp/quality_memo.cpp
  PUBLIC graspmap::object graspmap::hand
  PRIVATE Qhull::qhull_r)

# libxxhash has no CMake config on Debian 12.
find_library(GRASPMAP_XXHASH_LIBRARY NAMES xxhash REQUIRED)
find_path(GRASPMAP_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
graspmap_library(map LIGHT
  SOURCES map/nearest.cpp map/orientations.cpp map/grasp_map.cpp map/map_file.cpp map/mapped_map.cpp map/physics_results.cpp
  PUBLIC graspmap::core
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
  SOURCES sim/sim.cpp sim/study.cpp sim/human_operator.cpp sim/stats.cpp sim/study_stats.cpp
  PUBLIC graspmap::fixture)

# Exact hand-object collision (FCL, private) with a signed-distance pre-filter.
graspmap_library(collision
  SOURCES collision/hand_collision.cpp collision/capsule_mesh.cpp
  PUBLIC graspmap::object graspmap::hand
  PRIVATE fcl TBB::tbb)

graspmap_library(generate
  SOURCES generate/generate.cpp generate/pose_evaluator.cpp generate/job.cpp generate/config.cpp generate/batch_manifest.cpp
    generate/batch.cpp
    generate/pose/setup.cpp generate/pose/reach_cells.cpp generate/pose/stage_reach.cpp generate/pose/stage_body.cpp
    generate/pose/stage_take.cpp generate/pose/fingers_check.cpp generate/pose/stage_search.cpp generate/pose/stage_icr.cpp
  PUBLIC graspmap::map graspmap::grasp graspmap::object graspmap::hand graspmap::collision
  PRIVATE TBB::tbb yaml-cpp)
if(TARGET graspmap_generate)
  target_include_directories(graspmap_generate PRIVATE ${PROJECT_BINARY_DIR}/include)  # version.hpp (job provenance)
endif()

# The light map tools: map export/diff and replay scripts (the light `graspmap` commands: info,
# diff, export, replay, study). Map reader, runtime and yaml-cpp only (checked below).
graspmap_library(maptools LIGHT
  SOURCES io/map_export.cpp io/replay_io.cpp io/map_view.cpp io/physics_report.cpp io/pose_selection.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.hpp
  PUBLIC graspmap::map graspmap::sim
  PRIVATE yaml-cpp
  HEADERS io/map_export.hpp io/replay_io.hpp io/map_view.hpp io/physics_report.hpp io/pose_selection.hpp)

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

# The models' files (and the HDF5 export). Not the generator's or the runtime's formats: those live
# with their modules (generate/config, maptools), so io needs neither (checked below).
graspmap_library(io
  SOURCES io/object_io.cpp io/mesh_assimp.cpp io/mesh_formats.cpp io/cloud_pcl.cpp io/hand_yaml.cpp io/contacts_csv.cpp io/regions_io.cpp io/map_hdf5.cpp
          io/urdf.cpp io/urdf_model.cpp io/hand_file.cpp io/hand_urdf.cpp io/hand_urdf_geometry.cpp
  PUBLIC graspmap::object graspmap::hand graspmap::grasp graspmap::arm graspmap::map
  PRIVATE assimp::assimp graspmap_pcl yaml-cpp graspmap_hdf5 urdfdom::urdfdom_model ${GRASPMAP_TINYXML_LIBRARY}
  HEADERS io/object_io.hpp io/hand_yaml.hpp io/hand_file.hpp io/contacts_csv.hpp io/regions_io.hpp io/map_hdf5.hpp io/urdf.hpp)

# The umbrella: every module (not in a light-only build).
if(NOT GRASPMAP_LIGHT_ONLY)
  add_library(graspmap_all INTERFACE)
  add_library(graspmap::all ALIAS graspmap_all)
  set_target_properties(graspmap_all PROPERTIES EXPORT_NAME all)
  target_link_libraries(graspmap_all INTERFACE graspmap::core graspmap::object graspmap::hand graspmap::grasp graspmap::collision graspmap::map graspmap::generate graspmap::fixture graspmap::sim graspmap::maptools graspmap::arm graspmap::io)
  install(TARGETS graspmap_all graspmap_pcl graspmap_hdf5 EXPORT graspmapTargets)
endif()

# graspmap::base: the name graspmap::core had until the umbrella became graspmap::all (same library).
add_library(graspmap_base INTERFACE)
add_library(graspmap::base ALIAS graspmap_base)
set_target_properties(graspmap_base PROPERTIES EXPORT_NAME base)
target_link_libraries(graspmap_base INTERFACE graspmap::core)
install(TARGETS graspmap_base EXPORT graspmapLightTargets)

# The fixture and the map reader must stay light enough for a robot controller: no PCL, CGAL,
# assimp, OctoMap, NLopt, qhull or TBB anywhere in their link closure.
foreach(light graspmap_fixture graspmap_sim graspmap_map graspmap_core graspmap_maptools graspmap_arm)
  get_target_property(_libs ${light} LINK_LIBRARIES)
  foreach(_l IN LISTS _libs)
    if(_l MATCHES "pcl|PCL|CGAL|assimp|octomap|nlopt|NLopt|qhull|Qhull|TBB|tbb|fcl|mujoco|physics$|grasp$|object$|hand$|collision$|generate$|io$|all$")
      message(FATAL_ERROR "${light} must stay light (Eigen + map reader), but links ${_l}")
    endif()
  endforeach()
endforeach()

# graspmap::physics (MuJoCo): heavy, graspmap-full and the tests only (lib/physics/CMakeLists.txt).
# Added before the closure checks below, which cover it too. Not in a light-only build.
if(GRASPMAP_LIGHT_ONLY)
  return()  # the checks below are about the heavy libraries' arrows
endif()
add_subdirectory(physics)

# graspmap_link_closure(target out): every graspmap library in `target`'s link closure (direct and
# transitive, private links included), as graspmap_<name> target names.
function(graspmap_link_closure target out)
  set(_todo ${target})
  set(_seen)
  while(_todo)
    list(POP_FRONT _todo _t)
    get_target_property(_libs ${_t} LINK_LIBRARIES)
    get_target_property(_ilibs ${_t} INTERFACE_LINK_LIBRARIES)
    foreach(_l IN LISTS _libs _ilibs)
      if(NOT TARGET "${_l}")
        continue()
      endif()
      get_target_property(_real ${_l} ALIASED_TARGET)
      if(_real)
        set(_l ${_real})
      endif()
      if(_l MATCHES "^graspmap_" AND NOT _l IN_LIST _seen)
        list(APPEND _seen ${_l})
        list(APPEND _todo ${_l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${_seen} PARENT_SCOPE)
endfunction()

# The edges docs/ARCHITECTURE.md forbids beyond the light rule above, on the whole link closure:
# - io reads the models' inputs: it must not reach the generator, the runtime (their formats live
#   with them: generate/config, maptools) or the physics check.
# - Algorithms never see a file path: no library but the umbrella reaches io.
# - The light libraries reach no heavy one, physics (MuJoCo) included, on the whole closure too (the
#   direct-link rule above sees one level only).
graspmap_link_closure(graspmap_io _io_closure)
foreach(_forbidden graspmap_generate graspmap_collision graspmap_sim graspmap_fixture graspmap_maptools graspmap_physics graspmap_all)
  if(_forbidden IN_LIST _io_closure)
    string(REPLACE "graspmap_" "graspmap::" _name ${_forbidden})
    message(FATAL_ERROR "graspmap::io must not depend on ${_name} (docs/ARCHITECTURE.md), but reaches it")
  endif()
endforeach()
foreach(_module core object hand grasp collision generate map arm fixture sim maptools physics)
  graspmap_link_closure(graspmap_${_module} _closure)
  if(graspmap_io IN_LIST _closure OR graspmap_all IN_LIST _closure)
    message(FATAL_ERROR "graspmap::${_module} must not depend on graspmap::io or the umbrella (docs/ARCHITECTURE.md)")
  endif()
endforeach()
foreach(_light core base map arm fixture sim maptools)
  graspmap_link_closure(graspmap_${_light} _closure)
  foreach(_heavy object hand grasp collision generate io physics all)
    if(graspmap_${_heavy} IN_LIST _closure)
      message(FATAL_ERROR "graspmap::${_light} must stay light (docs/ARCHITECTURE.md), but reaches graspmap::${_heavy}")
    endif()
  endforeach()
endforeach()
