spikenerf_unit(sim common LINKS spikenerf::compiler_isa spikenerf::compiler_ir spikenerf::arch)
spikenerf_unit(sim ann LINKS spikenerf::sim_common spikenerf::workloads_nerf)
spikenerf_unit(sim reference LINKS spikenerf::sim_common)
spikenerf_unit(sim golden LINKS spikenerf::sim_common)
spikenerf_unit(sim systemc LINKS spikenerf::sim_common PkgConfig::SYSTEMC)
spikenerf_unit(sim render LINKS spikenerf::sim_common spikenerf::workloads)
spikenerf_folder(sim)
# libsystemc.so calls sc_main, which systemc_backend.cpp defines; force that object out of the
# archive in every executable that links the backend, whatever else it references (an ASan
# build's test_sim_render otherwise fails to link with "undefined reference to sc_main").
target_link_options(spikenerf_sim_systemc INTERFACE "LINKER:--undefined=sc_main")
# GCC 12 inlines SystemC's sc_event_list::auto_delete (sc_event.h:605, `delete this` behind a
# flag) into every sc_event_or_list assignment and reports -Wfree-nonheap-object on it: a false
# positive in the system header. It shows in the controller's list reset and, depending on
# inlining, in NeuronCore::fin_any(), so it is off for the SystemC units only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(spikenerf_sim_systemc PRIVATE -Wno-free-nonheap-object)
endif()
