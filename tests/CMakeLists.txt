# Numerical regression tests. Each asserts numbers that can fail; tolerances are
# explained next to each check.
function(plydem_test name)
  add_executable(test_${name} ${name}.cc)
  target_link_libraries(test_${name} plydem_lib)
  deal_ii_setup_target(test_${name})
  add_test(NAME ${name} COMMAND test_${name})
endfunction()

plydem_test(static_mechanics)
add_executable(test_wave_bar wave_bar.cc)
target_link_libraries(test_wave_bar plydem_lib)
deal_ii_setup_target(test_wave_bar)
add_test(NAME wave_bar COMMAND test_wave_bar ${CMAKE_SOURCE_DIR}/prm/verification/wave_bar.prm)
add_executable(test_vibration vibration.cc)
target_link_libraries(test_vibration plydem_lib)
deal_ii_setup_target(test_vibration)
add_test(NAME vibration COMMAND test_vibration ${CMAKE_SOURCE_DIR}/prm/verification/ss_beam_vibration.prm)
plydem_test(tied_plies)
plydem_test(interface_ties)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# A Python test run as NAME.py PLYDEM SOURCE_DIR WORK_DIR (WORK_DIR: tests/NAME of the
# build); PROCESSORS n for one that runs n plydem processes side by side.
function(plydem_script_test name)
  cmake_parse_arguments(ARG "" "PROCESSORS" "" ${ARGN})
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
           $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${name})
  if(ARG_PROCESSORS)
    set_tests_properties(${name} PROPERTIES PROCESSORS ${ARG_PROCESSORS})
  endif()
endfunction()
add_test(NAME command_line COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.py $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR})
# The quick-start scene: runs, completes, and keeps its energy balance within 1 %.
add_test(NAME quickstart COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_scene_check.py
         $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR}/prm/quickstart.prm ${CMAKE_CURRENT_BINARY_DIR}/quickstart 0.01)
# The quick-start plate coming apart under 4 x and 10 x pulses and other variants:
# the energy balance within 0.5 % (about a minute on one core).
plydem_script_test(energy_under_damage)
# Debonded plies slapping together for 1 ms: the balance within 0.05 %, and the watch
# naming the growth of the full contact penalty (four runs of about 5 s).
plydem_script_test(slapping_plies)
# What --check and the run say of symmetry planes a ply lacks and of plies that cannot
# crack (a few seconds).
plydem_script_test(model_warnings)
plydem_test(boundary_conditions)
plydem_test(hoffman_point)
plydem_test(hourglass_cell)
plydem_test(hoffman_cell)
# The section 6.1 beam, elastic and with Hoffman plasticity (two runs in parallel).
plydem_script_test(beam_plasticity PROCESSORS 2)
plydem_test(cohesive_law)
plydem_test(debonding_block)
plydem_test(interface_frame)
plydem_test(point_rows)
plydem_test(thread_splits)
plydem_test(face_shape)
# Fracture mechanics benchmarks (minutes each; one core per run).
add_test(NAME dcb_a COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dcb.py A
         $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/dcb_a)
# DCB-B on its two meshes, a test each (the finer one takes about 1.8 x as long).
add_test(NAME dcb_b COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dcb.py B:1mm
         $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/dcb_b)
add_test(NAME dcb_b_fine COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dcb.py B:0.75mm
         $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/dcb_b_fine)
plydem_script_test(enf)
plydem_script_test(mmb)
plydem_test(sliding_interface)
# Checkpoint and restart through the command line: SIGKILL, SIGTERM, SIGINT, changed
# scenes, damaged checkpoints, unwritable output.
plydem_script_test(restart)
add_executable(test_rebuild rebuild.cc)
target_link_libraries(test_rebuild plydem_lib)
deal_ii_setup_target(test_rebuild)
add_test(NAME rebuild COMMAND test_rebuild ${CMAKE_CURRENT_BINARY_DIR})
# Hostile input: seeded mutations of the quick-start scene under --check and short runs
# (two at a time).
add_executable(test_fuzz_check fuzz_check.cc)
target_link_libraries(test_fuzz_check plydem_lib)
deal_ii_setup_target(test_fuzz_check)
add_test(NAME fuzz_scene COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene.py
         $<TARGET_FILE:plydem> $<TARGET_FILE:test_fuzz_check> ${CMAKE_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scene)
set_tests_properties(fuzz_scene PROPERTIES PROCESSORS 2)
# Intra-ply fracture: transverse tension on two meshes, in-plane shear, fragmentation,
# fragments pushed back together (seconds).
plydem_script_test(intra_ply_fracture)
# The same with the crack faces' springs fitted to the step and contact by impulses.
add_test(NAME intra_ply_fracture_fitted
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/intra_ply_fracture.py
                 $<TARGET_FILE:plydem> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/intra_ply_fracture_fitted fitted)
# Fibre-aligned meshes of off-axis plies: the meshes, and strips that crack along their
# fibres at the strength (a minute).
plydem_script_test(fibre_aligned_fracture)
plydem_test(crack_insertion)
plydem_test(crack_imminence)
# The rigid impactor: contact geometry, momentum exchanged to round-off, crack faces as
# contact surfaces (seconds).
plydem_test(impactor_contact)
# Hertz impact of a rigid sphere on an elastic block; restart mid-contact (about a minute).
plydem_script_test(impactor)
# Unstructured ply meshes from Gmsh: patch test on non-matching imported plies, bad
# meshes refused (seconds).
add_executable(test_plane_mesh plane_mesh.cc)
target_link_libraries(test_plane_mesh plydem_lib)
deal_ii_setup_target(test_plane_mesh)
add_test(NAME plane_mesh COMMAND test_plane_mesh ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plane_mesh)
# The quick-start plate on unstructured meshes against structured grids (about 30 s).
plydem_script_test(unstructured_plate)
# The projected delamination area (seconds).
plydem_test(impact_measures)
# FE/DE regions: a discrete centre and a continuum rim against the all-discrete plate
# (two runs side by side, then one with damage; about a minute).
plydem_script_test(fe_de_regions PROCESSORS 2)
# The paper's section 6.2 plate, coarse and fine mesh side by side, to 12 us (about 20 s).
plydem_script_test(paper_plate_6_2 PROCESSORS 2)
# The paper's section 6.1 beam with fracture on a coarser mesh, to just past its first
# crack (about 30 s).
plydem_script_test(paper_beam_6_1)
# The paper's section 6.3 plate (32 000 wedges, delamination and fracture) to 5 us (about 40 s).
plydem_script_test(paper_plate_6_3 PROCESSORS 2)
# The sweep tool (scripts/sweep.py) on the beam: table, errors, Pareto front, failures.
plydem_script_test(sweep_tool PROCESSORS 2)
# Selective mass scaling on a graded beam: the step, where the mass goes, the frequency.
plydem_script_test(mass_scaling)
# The quick start punched into fragments at 8 and 16 x its pulse (ties, fitted crack
# faces): the energy balance within 0.5 % (two runs of about 8 s side by side).
plydem_script_test(fragmenting_plate PROCESSORS 2)
# The quick start at the edges of the settings: completes within 0.5 % or stops with exit 3.
plydem_script_test(stability_extremes PROCESSORS 2)
plydem_test(advisor)
plydem_script_test(advisor_dcb)
plydem_script_test(mpi_runs PROCESSORS 2)
# The longest tests first, as measured (seconds, `ctest -j2` on two cores): on a fresh
# build ctest has no timings of its own, and a long test started last runs alone.
foreach(entry enf:140 dcb_b_fine:120 mpi_runs:110 mmb:105 dcb_a:103 stability_extremes:92 impactor:82 dcb_b:70
              command_line:76 fe_de_regions:39 paper_plate_6_3:37 advisor_dcb:36 paper_beam_6_1:35
              fuzz_scene:31 energy_under_damage:28 slapping_plies:20 restart:28 sliding_interface:25 beam_plasticity:20)
  string(REPLACE ":" ";" pair ${entry})
  list(GET pair 0 name)
  list(GET pair 1 seconds)
  set_tests_properties(${name} PROPERTIES COST ${seconds})
endforeach()
