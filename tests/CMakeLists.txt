# Per-test timeout (s); the asan preset raises it (instrumented generation tests take longer).
set(GRASPMAP_TEST_TIMEOUT 600 CACHE STRING "Timeout of each discovered unit test, s")
include(GoogleTest)
find_package(GTest REQUIRED)

# The light-only build (GRASPMAP_LIGHT_ONLY, top CMakeLists.txt) has no graspmap::all: its tests are the
# light ones, first below, linked with the light libraries.
if(GRASPMAP_LIGHT_ONLY)
  set(_graspmap_test_libraries graspmap::maptools graspmap::sim graspmap::fixture graspmap::arm graspmap::map graspmap::core)
else()
  set(_graspmap_test_libraries graspmap::all)
endif()

# graspmap_test(name sources... [LABELS labels...]): one test binary, its tests discovered by CTest.
function(graspmap_test name)
  cmake_parse_arguments(ARG "" "" "LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${_graspmap_test_libraries} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE GRASPMAP_BIN="$<TARGET_FILE:graspmap>"
                                             GRASPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  graspmap_set_warnings(${name})
  set(properties TIMEOUT ${GRASPMAP_TEST_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

# ---- the light tests (also in a light-only build) ----
graspmap_test(core_test core/json_test.cpp core/random_test.cpp core/format_test.cpp core/files_test.cpp core/geometry_test.cpp
  core/number_list_test.cpp core/bytes_test.cpp core/distance_transform_test.cpp core/require_test.cpp core/progress_test.cpp
  core/shard_test.cpp)
graspmap_test(map_test map/nearest_test.cpp map/orientations_test.cpp map/map_file_test.cpp map/physics_results_test.cpp
  map/grasp_map_test.cpp map/mapped_map_test.cpp)
target_link_libraries(map_test PRIVATE ${GRASPMAP_XXHASH_LIBRARY})
# Links graspmap::fixture only: proves the runtime target builds without the heavy libraries.
add_executable(fixture_test fixture/fixture_test.cpp)
target_link_libraries(fixture_test PRIVATE graspmap::fixture GTest::gtest GTest::gtest_main)
target_include_directories(fixture_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(fixture_test PRIVATE GRASPMAP_BIN="$<TARGET_FILE:graspmap>" GRASPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
graspmap_set_warnings(fixture_test)
gtest_discover_tests(fixture_test DISCOVERY_TIMEOUT 60)
graspmap_test(sim_test sim/sim_test.cpp sim/study_test.cpp sim/human_operator_test.cpp sim/stats_test.cpp)

# CI keeps the style (docs/ARCHITECTURE.md, "Style kept by the build"): clang-format on the C++ lines
# changed since .ci/format-baseline (skipped, exit 77, without git history or clang-format), and no
# function body in lib/ or apps/ over 150 lines but the allowlisted debt.
add_test(NAME Style.Format COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_format.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Style.Format PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME Style.FunctionSize COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_function_size.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Style.FunctionSize PROPERTIES TIMEOUT 120)
add_test(NAME Style.ScriptsAnswerHelpAndRefuseUnknownOptions
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/support/style_scripts_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Style.ScriptsAnswerHelpAndRefuseUnknownOptions PROPERTIES TIMEOUT 60)
add_test(NAME Style.CommitCheckJudgesMessages
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/support/check_commits_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Style.CommitCheckJudgesMessages PROPERTIES TIMEOUT 60)

# The light commands must not load the heavy libraries (issue: `graspmap info` in milliseconds):
# the user-facing executable's dynamic dependencies hold none of them.
add_test(NAME Cli.LightExecutableLoadsNoHeavyLibrary
         COMMAND sh -c "! ldd \"$1\" | grep -E -i 'pcl|vtk|cgal|gmp|mpfr|assimp|octomap|nlopt|qhull|tbb|fcl|mpi|mujoco|Qt' && ldd \"$1\" | grep -q yaml-cpp"
                 sh $<TARGET_FILE:graspmap>)

# The CMake package (docs/BUILDING.md): what is installed, each installed header alone, a CXX-only
# consumer of graspmap::all and a light one without the heavy packages.
add_test(NAME PackageConfig.FindPackageFromInstallTree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<IF:$<BOOL:${GRASPMAP_LIGHT_ONLY}>,1,0>)
set_tests_properties(PackageConfig.FindPackageFromInstallTree PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
# A GRASPMAP_LIGHT_ONLY=ON configure, build and install of this source tree in build/tests/light-only.
if(NOT GRASPMAP_LIGHT_ONLY)
  add_test(NAME PackageConfig.LightOnlyConfigureAndInstall
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/light_only_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(PackageConfig.LightOnlyConfigureAndInstall PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# ---- the tests that need the heavy libraries (not in a light-only build) ----
if(GRASPMAP_LIGHT_ONLY)
  return()
endif()

graspmap_test(object_test object/mesh_test.cpp object/sampling_test.cpp object/cylinder_test.cpp
                          object/object_model_test.cpp object/point_cloud_test.cpp)
graspmap_test(hand_test hand/kinematics_test.cpp hand/reach_bound_test.cpp hand/workspace_test.cpp hand/small_ldlt_test.cpp)
# The small LDLT test reaches the private header lib/hand/small_ldlt.hpp.
target_include_directories(hand_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/hand)
graspmap_test(grasp_test grasp/quality_test.cpp grasp/icr_test.cpp grasp/support_bounds_test.cpp grasp/icr_contacts_test.cpp
              grasp/hull6_test.cpp grasp/quality_memo_test.cpp)
# The hull test reaches the private hull headers of lib/grasp (hull6, the qhull reference).
target_include_directories(grasp_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/grasp)
graspmap_test(collision_test collision/hand_collision_test.cpp collision/capsule_mesh_test.cpp)
# The capsule test reaches the private exact test of lib/collision.
target_include_directories(collision_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/collision)
graspmap_test(generate_test generate/generate_test.cpp generate/job_test.cpp generate/config_test.cpp
  generate/batch_manifest_test.cpp generate/batch_test.cpp generate/any_pose_test.cpp)
# The per-pose stages one by one; the tests reach the private headers of lib/generate/pose.
graspmap_test(generate_pose_test generate/pose/setup_test.cpp generate/pose/reach_cells_test.cpp
  generate/pose/stage_reach_test.cpp generate/pose/stage_body_test.cpp generate/pose/stage_take_test.cpp
  generate/pose/fingers_check_test.cpp generate/pose/stage_search_test.cpp generate/pose/stage_icr_test.cpp)
target_include_directories(generate_pose_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/generate/pose)
graspmap_test(arm_test arm/arm_test.cpp arm/arm_files_test.cpp)
graspmap_test(io_test io/object_io_test.cpp io/hand_yaml_test.cpp io/hand_urdf_test.cpp io/contacts_csv_test.cpp io/mesh_formats_test.cpp
  io/map_export_test.cpp io/replay_io_test.cpp io/regions_io_test.cpp io/map_view_test.cpp
  io/physics_report_test.cpp io/pose_selection_test.cpp)
# The physics check (MuJoCo, lib/physics): its own binary, the only test that links graspmap::physics.
graspmap_test(physics_test physics/decomposition_test.cpp physics/grasp_check_test.cpp physics/physics_cli_test.cpp
  physics/results_rows_test.cpp physics/robustness_test.cpp)
target_link_libraries(physics_test PRIVATE graspmap::physics)
add_dependencies(physics_test graspmap)
graspmap_test(cli_test cli/cli_test.cpp cli/physics_results_cli_test.cpp cli/cli_contract_test.cpp cli/study_cli_test.cpp
  cli/readme_commands_test.cpp)
add_dependencies(cli_test graspmap)

if(GRASPMAP_WITH_MPI AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME Mpi.TwoRanksGiveTheSingleRunMap
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_test.sh $<TARGET_FILE:graspmap> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.TwoRanksGiveTheSingleRunMap PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_test(NAME Mpi.TwoRanksGiveTheSinglePhysicsRun
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_physics_test.sh $<TARGET_FILE:graspmap> ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.TwoRanksGiveTheSinglePhysicsRun PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# Mutation fuzzer (docs/robustness.md): `ctest -L fuzz`; failing inputs land in build/tests/fuzz-failures.
graspmap_test(fuzz_test fuzz/fuzz_test.cpp fuzz/fuzz_cli_test.cpp fuzz/fuzz_corpus_test.cpp LABELS fuzz)
target_compile_definitions(fuzz_test PRIVATE GRASPMAP_FUZZ_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/fuzz-failures")
add_dependencies(fuzz_test graspmap)

# Independent re-check of every stored map pose (dense points + CGAL inside test; no lib/collision, no FCL).
graspmap_test(validity_test validity/independent_check_test.cpp)


# The HDF5 export read back with h5py (python3-h5py, python3-pytest: scripts/setup.sh).
add_test(NAME Python.Hdf5Export COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_hdf5_export.py)
set_tests_properties(Python.Hdf5Export PROPERTIES ENVIRONMENT "GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 300)

# The viewer in headless Chromium (chromium, libjs-three: scripts/setup.sh); the screenshot is left
# in the build's tests/ directory (viewer.png).
add_test(NAME Python.Viewer COMMAND /usr/bin/python3 -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_viewer.py)
set_tests_properties(Python.Viewer PROPERTIES
  ENVIRONMENT "GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};GRASPMAP_SHOT_DIR=${CMAKE_CURRENT_BINARY_DIR}"
  TIMEOUT 600)


# The Python module (python/, docs/python.md) with pytest, against the CLI's CSV and JSON output.
# Its own interpreter (Python3_EXECUTABLE, /usr/bin/python3 by default): the module's ABI is that one's.
if(GRASPMAP_BUILD_PYTHON)
  add_test(NAME Python.Bindings
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bindings.py)
  set_tests_properties(Python.Bindings PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
  # graspmap.physics_labels against the physics command's CSV.
  add_test(NAME Python.PhysicsLabels
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_physics_labels.py)
  set_tests_properties(Python.PhysicsLabels PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
  # Object and hand models from files (graspmap._models, imported on first use) against the CLI.
  add_test(NAME Python.Models
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_models.py)
  set_tests_properties(Python.Models PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
  # The package pip installs (pyproject.toml, python/backend/): fresh venvs, offline, `pip install
  # <source>` and a `python3 -m build --wheel` wheel, imported without PYTHONPATH. The backend reuses
  # this build directory (GRASPMAP_WHEEL_BUILD_DIR), so the test compiles nothing.
  add_test(NAME Python.PipInstall
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_wheel.py)
  set_tests_properties(Python.PipInstall PROPERTIES
    ENVIRONMENT "GRASPMAP_BIN=$<TARGET_FILE:graspmap>;GRASPMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};GRASPMAP_PYTHON=${Python3_EXECUTABLE};GRASPMAP_WHEEL_BUILD_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 600)
  # Like Cli.LightExecutableLoadsNoHeavyLibrary: `import graspmap` must not pull in the heavy libraries.
  add_test(NAME Python.ModuleLoadsNoHeavyLibrary
           COMMAND sh -c "! ldd \"$1\" | grep -E -i 'pcl|vtk|cgal|gmp|mpfr|assimp|octomap|nlopt|qhull|tbb|fcl|mpi|hdf5|yaml|Qt'"
                   sh $<TARGET_FILE:graspmap_python>)
endif()
