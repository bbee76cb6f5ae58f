# cmake -DGEN=dir -DUSE=dir -P rename_profiles.cmake: copies the profiles that
# spikenerf_rtl_train wrote (GCC -fprofile-generate=GEN names each after its object's path,
# '/' as '#') to the names the same sources' objects in spikenerf_rtl look for in USE.
file(GLOB _gcda RELATIVE ${GEN} ${GEN}/*.gcda)
if(NOT _gcda)
  message(FATAL_ERROR "rename_profiles: the training wrote no profile into ${GEN}")
endif()
file(MAKE_DIRECTORY ${USE})
foreach(_f ${_gcda})
  string(REPLACE "#spikenerf_rtl_train.dir#" "#spikenerf_rtl.dir#" _t "${_f}")
  file(COPY_FILE ${GEN}/${_f} ${USE}/${_t})
endforeach()
