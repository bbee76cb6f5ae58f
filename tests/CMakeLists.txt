# One GoogleTest executable per unit folder under tests/, named test_<folder>.
spikenerf_test(workloads workloads LINKS spikenerf::workloads)
spikenerf_test(arch arch LINKS spikenerf::arch)
spikenerf_test(compiler compiler LINKS spikenerf::compiler)
spikenerf_test(sim_reference sim_reference LINKS spikenerf::sim_reference spikenerf::sim_ann spikenerf::sim_render spikenerf::compiler spikenerf::workloads_train)
spikenerf_test(sim_golden sim_golden LINKS spikenerf::sim_golden spikenerf::sim_render spikenerf::compiler)
spikenerf_test(sim_systemc sim_systemc LINKS spikenerf::sim_systemc spikenerf::sim_golden spikenerf::compiler)
spikenerf_test(sim_render sim_render LINKS spikenerf::sim)
spikenerf_test(rtl rtl LINKS spikenerf::rtl spikenerf::sim_golden spikenerf::compiler spikenerf::sim_systemc)
spikenerf_test(reports reports LINKS spikenerf::reports)
spikenerf_test(e2e e2e LINKS spikenerf::reports)
add_dependencies(test_e2e spikenerf)  # runs the cli binary (`spikenerf demo`)
spikenerf_test(robustness robustness LINKS spikenerf::reports spikenerf::compiler)
if(SPIKENERF_FUZZ)
  add_subdirectory(fuzz)
endif()

# `spikenerf sweep --slurm` against a real one-node Slurm on this machine (label slurm). The
# fixture brings it up before the test and stops it after (scripts/slurm-local), so the README's
# ctest line, and so .ci/run, runs the test with no setup; a Slurm already up is used and left up.
set(slurm_sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm/sweep_slurm.sh)
add_test(NAME slurm_start COMMAND ${slurm_sh} start ${SPIKENERF_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME slurm_sweep COMMAND ${slurm_sh} run ${SPIKENERF_SOURCE_DIR} ${CMAKE_BINARY_DIR} $<TARGET_FILE:spikenerf>)
add_test(NAME slurm_stop COMMAND ${slurm_sh} stop ${SPIKENERF_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(slurm_start PROPERTIES FIXTURES_SETUP slurm LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 120)
set_tests_properties(slurm_sweep PROPERTIES FIXTURES_REQUIRED slurm LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600
                     RESOURCE_LOCK slurm)
set_tests_properties(slurm_stop PROPERTIES FIXTURES_CLEANUP slurm LABELS slurm TIMEOUT 120)
