spikenerf_unit(reports src LINKS spikenerf::sim spikenerf::rtl)
spikenerf_folder(reports)
