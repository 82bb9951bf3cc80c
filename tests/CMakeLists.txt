find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per tier; every test is registered with CTest by name.
function(orthopd_test_tier tier)
  file(GLOB tier_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*.cpp)
  add_executable(${tier}_tests ${tier_sources})
  target_link_libraries(${tier}_tests PRIVATE orthopd_core GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${tier}_tests PRIVATE
    ORTHOPD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ORTHOPD_CLI="$<TARGET_FILE:orthopd>")
  add_dependencies(${tier}_tests orthopd)
  gtest_discover_tests(${tier}_tests TEST_PREFIX "${tier}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${tier})
endfunction()

orthopd_test_tier(unit)
orthopd_test_tier(physics)
orthopd_test_tier(regression)

# A run that kills itself mid-way, for the physics tier's "what a dead run leaves" test.
add_executable(crash_run helpers/crash_run.cpp)
target_link_libraries(crash_run PRIVATE orthopd_core)
add_dependencies(physics_tests crash_run)
target_compile_definitions(physics_tests PRIVATE ORTHOPD_CRASH_RUN="$<TARGET_FILE:crash_run>")
# The resume tests rewrite a checkpoint's CRC-32 (zlib) to show what else refuses it.
target_link_libraries(physics_tests PRIVATE ZLIB::ZLIB)

# Writes docs/scene-format.md's key reference from the scene schema (the unit test
# SceneKeyReference.CommittedPageIsCurrent says when to run it).
add_executable(scene_keys_doc helpers/scene_keys_doc.cpp)
target_link_libraries(scene_keys_doc PRIVATE orthopd_core)

# Tools tier: the output files read by Debian's python3-h5py, the plot and montage tools,
# and ParaView opening the XDMF sidecar (skipped, exit 77, without pvpython). Debian's
# python3 is the one with python3-h5py and python3-matplotlib; a python3 earlier on PATH
# (pyenv, a venv) may lack them, so the first that imports both is used.
find_program(ORTHOPD_PATH_PYTHON3 python3)
set(orthopd_python "")
foreach(candidate ${ORTHOPD_PATH_PYTHON3} /usr/bin/python3)
  if(NOT orthopd_python AND EXISTS "${candidate}")
    execute_process(COMMAND "${candidate}" -c "import h5py, matplotlib, PIL"
                    RESULT_VARIABLE import_failed OUTPUT_QUIET ERROR_QUIET)
    if(NOT import_failed)
      set(orthopd_python "${candidate}")
    endif()
  endif()
endforeach()
set(tools_fixture ${CMAKE_SOURCE_DIR}/tests/fixtures/small-crack.toml)
if(orthopd_python)
  foreach(name bench_tools calibrate doc_citations docs edge_damage_study ensembles fiber_sweep fields_h5 format lammps_deck lammps_peer layers make_results mpi_scaling_report package plot_tools paraview_xdmf separation_study stability_report study timestep_study)
    add_test(NAME tools.${name}
             COMMAND ${orthopd_python} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_${name}.py
                     $<TARGET_FILE:orthopd> ${tools_fixture} ${CMAKE_SOURCE_DIR})
    set_tests_properties(tools.${name} PROPERTIES LABELS tools SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
else()
  add_test(NAME tools.python
           COMMAND sh -c "echo 'no python3 with h5py, matplotlib and PIL: bash tools/setup.sh'; exit 1")
  set_tests_properties(tools.python PROPERTIES LABELS tools)
endif()

# MPI tier (a build with ORTHOPD_MPI): every paper scene on one process and on 1, 2 and 4
# ranks, compared to the last bit by tools/compare_runs.py.
if(ORTHOPD_MPI)
  if(NOT orthopd_python)
    message(FATAL_ERROR "the MPI tier needs python3 with h5py: bash tools/setup.sh --mpi")
  endif()
  file(GLOB mpi_scenes ${CMAKE_SOURCE_DIR}/scenes/*.toml)
  foreach(scene ${mpi_scenes})
    get_filename_component(name ${scene} NAME_WE)
    add_test(NAME mpi.Identity/${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_identity.sh $<TARGET_FILE:orthopd> ${MPIEXEC_EXECUTABLE}
                     ${orthopd_python} ${CMAKE_SOURCE_DIR}/tools/compare_runs.py ${scene}
                     ${CMAKE_CURRENT_BINARY_DIR}/mpi-runs/${name})
    set_tests_properties(mpi.Identity/${name} PROPERTIES LABELS mpi TIMEOUT 600)
  endforeach()
  set(mpi_args $<TARGET_FILE:orthopd> ${MPIEXEC_EXECUTABLE} ${orthopd_python} ${CMAKE_SOURCE_DIR}/tools/compare_runs.py)
  # A run that blows up (2 dt_crit) fails at the same step with the same partial results.
  add_test(NAME mpi.Identity/plate-hole-0-unstable
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_identity.sh ${mpi_args}
                   ${CMAKE_SOURCE_DIR}/scenes/plate-hole-0.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi-runs/unstable
                   --set time.dt=2e-7 --set metrics.interval=2e-7 --set time.allow_unstable_dt=true)
  # Mixed precision (docs/model.md section 19): a breaking Weibull scene, the same bits on every rank count.
  add_test(NAME mpi.Identity/concrete-0-m10-mixed
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_identity.sh ${mpi_args}
                   ${CMAKE_SOURCE_DIR}/scenes/concrete-0-m10.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi-runs/mixed
                   --set "numerics.precision=\"mixed\"")
  set_tests_properties(mpi.Identity/concrete-0-m10-mixed PROPERTIES LABELS mpi TIMEOUT 600)
  # Stopped on 2 ranks by a signal to one of them, resumed on 4.
  add_test(NAME mpi.StopOnOneRankAndResumeOnFour
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_resume.sh ${mpi_args}
                   ${CMAKE_SOURCE_DIR}/scenes/concrete-iso.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi-runs/resume)
  set_tests_properties(mpi.Identity/plate-hole-0-unstable mpi.StopOnOneRankAndResumeOnFour
                       PROPERTIES LABELS mpi TIMEOUT 600)
endif()
