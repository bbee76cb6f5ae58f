spikenerf_unit(arch src LINKS spikenerf::workloads_io yaml-cpp fmt::fmt)
spikenerf_folder(arch)
