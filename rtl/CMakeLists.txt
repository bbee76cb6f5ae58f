# The RTL target: rtl/src verilated into C++, plus the harness in rtl/tb that implements
# the sim backend interface. Until rtl/src has a top module this is an interface placeholder.
#
# One architecture spec sizes the hardware: SPIKENERF_RTL_ARCH (a config of arch/configs) gives
# the cores, lanes, encoder and ETS lanes, the spike FIFO depth and the packet memory as
# snpu_top parameters (-G), and the same numbers go to the harness in snpu_params.h. Any spec
# up to these maxima then runs on the one verilated model through the configuration registers.
set(SPIKENERF_RTL_ARCH "default" CACHE STRING "arch/configs spec whose sizes the verilated SNPU has")
option(SPIKENERF_RTL_COVERAGE "Verilate rtl/src with --coverage-line (scripts/rtl_coverage)" OFF)
# Waveforms cost speed even when no trace file is open (a traced model keeps the signals it
# dumps and marks its activity every cycle), so only a build that asks for them has them.
option(SPIKENERF_RTL_TRACE "Verilate snpu_top with --trace-fst (RtlOptions::fst_trace waveforms)" OFF)
set(SPIKENERF_RTL_VERILATOR_ARGS "" CACHE STRING "Extra Verilator arguments for snpu_top (e.g. --prof-cfuncs for a profile)")
# GCC profile-guided optimisation of the verilated model: the build compiles an instrumented
# copy (spikenerf_rtl_train), runs it on a few random programs (rtl/pgo) and compiles the
# model's sources in spikenerf_rtl with that profile (the harness has none). On by default where it applies (GCC, Release,
# neither coverage nor sanitizers); the regression checks the optimised model like any other.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT SPIKENERF_RTL_COVERAGE
   AND NOT SPIKENERF_SANITIZE)
  set(_pgo_default ON)
else()
  set(_pgo_default OFF)
endif()
option(SPIKENERF_RTL_PGO "Profile-guided optimisation of the verilated model (GCC; trained at build time)" ${_pgo_default})
set(SPIKENERF_RTL_MODEL_CXX_FLAGS "" CACHE STRING "Extra C++ flags for the verilated model's sources only (e.g. -g for perf annotate)")

file(GLOB rtl_sv CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.sv)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/snpu_top.sv)
  set(_spec ${SPIKENERF_SOURCE_DIR}/arch/configs/${SPIKENERF_RTL_ARCH}.yaml)
  if(NOT EXISTS ${_spec})
    message(FATAL_ERROR "SPIKENERF_RTL_ARCH=${SPIKENERF_RTL_ARCH}: no file ${_spec}")
  endif()
  file(READ ${_spec} _yaml)
  function(_snpu_key out regex)
    string(REGEX MATCH "${regex}" _m "${_yaml}")
    if(NOT _m)
      message(FATAL_ERROR "${_spec}: cannot find '${regex}' for the RTL parameters")
    endif()
    set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
  endfunction()
  _snpu_key(_cores "\ncores: *([0-9]+)")
  _snpu_key(_lanes "\nlanes_per_core: *([0-9]+)")
  _snpu_key(_enc "\nencoder: *{ *lanes: *([0-9]+)")
  _snpu_key(_ets "\nets: *{ *lanes: *([0-9]+)")
  _snpu_key(_depth "\nspike_fifo: *{ *depth: *([0-9]+)")
  _snpu_key(_packet "\npacket: *{ *samples: *([0-9]+)")
  # The FIFO ring is a power of two >= the spec's depth (the depth itself is a register).
  function(_snpu_ring out depth)
    set(_r 2)
    while(_r LESS ${depth})
      math(EXPR _r "${_r} * 2")
    endwhile()
    set(${out} ${_r} PARENT_SCOPE)
  endfunction()
  _snpu_ring(_maxd ${_depth})
  # The packet memory holds the spec's packet.samples; the other memory sizes are enough for
  # the regression and a NeRF crop (checked at run time).
  set(SNPU_PARAMS
    NCores=${_cores} NLanes=${_lanes} ELanes=${_enc} NEts=${_ets} MaxLinks=16
    MaxP=${_packet} MaxL=16 MaxIn=256 MaxN=256 MaxCode=256 WDepth=16384 BDepth=256 VDepth=16384)
  # Two builds of snpu_top (docs/architecture.md, "Two verilated models"; the harness picks one
  # per program, rtl_model_for): the windowed model (Vsnpu_top) has WMax spike-buffer window
  # slots, batches of up to SMax samples (the lane membrane file, the batch's sample list),
  # BMax entries of the lane psum file (W·S <= BMax) and PuMax neuron-update units per lane
  # (time_batch.update_units). A spike id {slot, batch index, neuron} is 16 bits:
  # clog2(WMax) + clog2(SMax) + clog2(MaxN) <= 16 (snpu_spike_buf checks it). Sized for
  # default_ptb (W 16, B 4, psum_entries 64) and default_tb (W 4, B 8); its FIFO ring holds at
  # least default_ptb's spike_fifo.depth 256. The event model (Vsnpu_event) is built without
  # windows (Windows=0, PuMax=1) and with the spec's FIFO ring, so programs without WIN pay
  # nothing for them.
  _snpu_ring(_win_maxd 256)
  if(_win_maxd LESS _maxd)
    set(_win_maxd ${_maxd})
  endif()
  set(SNPU_WIN_PARAMS MaxD=${_win_maxd} WMax=16 SMax=8 BMax=64 PuMax=4)
  set(SNPU_EVENT_PARAMS MaxD=${_maxd} Windows=0 WMax=1 SMax=1 BMax=1 PuMax=1)
  if(SPIKENERF_RTL_COVERAGE)
    set(_cov true)
  else()
    set(_cov false)
  endif()
  # -G arguments and the harness's constants: shared (kX), of the windowed model (kX) and of
  # the event model (kEventX).
  set(_hdefs "")
  foreach(_set shared win event)
    set(_gargs_${_set} "")
    if(_set STREQUAL "shared")
      set(_kvs ${SNPU_PARAMS})
    elseif(_set STREQUAL "win")
      set(_kvs ${SNPU_WIN_PARAMS})
    else()
      set(_kvs ${SNPU_EVENT_PARAMS})
    endif()
    foreach(kv ${_kvs})
      string(REPLACE "=" ";" _kv ${kv})
      list(GET _kv 0 _k)
      list(GET _kv 1 _v)
      list(APPEND _gargs_${_set} -G${kv})
      if(_set STREQUAL "event")
        string(APPEND _hdefs "constexpr int kEvent${_k} = ${_v};\n")
      else()
        string(APPEND _hdefs "constexpr int k${_k} = ${_v};\n")
      endif()
    endforeach()
  endforeach()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/snpu_params.h.in
    "#pragma once\n// Generated by rtl/CMakeLists.txt from arch/configs/${SPIKENERF_RTL_ARCH}.yaml: the snpu_top\n// parameters the verilated model was built with.\nnamespace spikenerf::rtl::params {\nconstexpr const char* kArch = \"${SPIKENERF_RTL_ARCH}\";\nconstexpr bool kCoverage = ${_cov};\n${_hdefs}}\n")
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/snpu_params.h.in
    ${CMAKE_CURRENT_BINARY_DIR}/generated/snpu_params.h COPYONLY)
  message(STATUS "  rtl            : snpu_top sized by ${SPIKENERF_RTL_ARCH}: ${SNPU_PARAMS}, windowed ${SNPU_WIN_PARAMS}, event ${SNPU_EVENT_PARAMS} (coverage=${SPIKENERF_RTL_COVERAGE}, pgo=${SPIKENERF_RTL_PGO}, trace=${SPIKENERF_RTL_TRACE})")

  file(GLOB tb_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tb/*.cpp)
  add_library(spikenerf_rtl STATIC ${tb_srcs})
  target_include_directories(spikenerf_rtl PUBLIC ${SPIKENERF_SOURCE_DIR}
    PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(spikenerf_rtl PUBLIC spikenerf::sim_common spikenerf::arch)
  # GCC 12 at -O2 with -fsanitize=null miscompiles the null check it adds to Verilated's
  # thread-local accessors (Verilated::threadContextp(), verilated.h:717/722) when they are
  # inlined into the harness: the branch to the UBSan handler reuses the flags of the preceding
  # "is there a TLS init function" test, so a valid thread-local is reported as "member access
  # within null pointer of type 'struct ThreadLocal'" (RtlEts.*, RtlSpikeFifo.* in the ASan
  # build). Only the null check, only in the harness, only for that compiler; every other
  # sanitizer stays on.
  if(SPIKENERF_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(spikenerf_rtl PRIVATE -fno-sanitize=null)
  endif()
  list(FILTER rtl_sv EXCLUDE REGEX "snpu_pkg\\.sv$")
  set(_vargs -Wall -O3 --x-assign fast --x-initial fast)
  if(SPIKENERF_RTL_TRACE)
    list(APPEND _vargs --trace-fst)
  endif()
  if(SPIKENERF_RTL_COVERAGE)
    list(APPEND _vargs --coverage-line)
  endif()
  foreach(_m top event)
    if(_m STREQUAL "top")
      set(_mg ${_gargs_shared} ${_gargs_win})
    else()
      set(_mg ${_gargs_shared} ${_gargs_event})
    endif()
    verilate(spikenerf_rtl
      SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/snpu.vlt ${CMAKE_CURRENT_SOURCE_DIR}/src/snpu_pkg.sv ${rtl_sv}
      TOP_MODULE snpu_top PREFIX Vsnpu_${_m}
      INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/src
      VERILATOR_ARGS ${_vargs} ${_mg} ${SPIKENERF_RTL_VERILATOR_ARGS})
  endforeach()
  # Single-unit models for the per-module benches (rtl/tb/unit_benches.cpp), at fixed sizes.
  foreach(_u snpu_neuron snpu_encoder snpu_ets snpu_spike_fifo)
    set(_ug "")
    if(SPIKENERF_RTL_COVERAGE)
      list(APPEND _ug --coverage-line)
    endif()
    if(_u STREQUAL "snpu_encoder")
      list(APPEND _ug -GELanes=4)
    elseif(_u STREQUAL "snpu_spike_fifo")
      list(APPEND _ug -GMaxD=8 -GNLanes=4)
    endif()
    verilate(spikenerf_rtl
      SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/snpu.vlt ${CMAKE_CURRENT_SOURCE_DIR}/src/snpu_pkg.sv
              ${CMAKE_CURRENT_SOURCE_DIR}/src/${_u}.sv
      TOP_MODULE ${_u} PREFIX V${_u}
      INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/src
      VERILATOR_ARGS -Wall -O3 ${_ug})
  endforeach()
  # Verilated code is not ours: Verilator's runtime (verilated_*.cpp) and the generated model
  # build with -w, and its headers are system headers for the harness, so -Wall -Wextra stays
  # on for rtl/tb/*.cpp only.
  # With SPIKENERF_RTL_PGO these sources use the training's profile in spikenerf_rtl (not in
  # spikenerf_rtl_train, which compiles the same files to write it); the harness has none.
  set(_pgo_use ${CMAKE_CURRENT_BINARY_DIR}/pgo/use)
  set(_model_opts -w ${SPIKENERF_RTL_MODEL_CXX_FLAGS})
  if(SPIKENERF_RTL_PGO)
    # profile.h (empty, written by the training) makes each object depend on the profile it was
    # compiled with: a new training (another training set in rtl/pgo) recompiles the model. It is
    # named relative to the build folder (where the compiler runs), as the training's output is,
    # so the compiler's dependency list and the build graph name the same file.
    file(RELATIVE_PATH _pgo_h ${CMAKE_BINARY_DIR} ${_pgo_use}/profile.h)
    list(APPEND _model_opts "$<$<STREQUAL:$<TARGET_PROPERTY:NAME>,spikenerf_rtl>:-fprofile-use=${_pgo_use};-fprofile-partial-training;-Wno-error=coverage-mismatch;-include;${_pgo_h}>")
  endif()
  # In a sanitizer build the generated models (not Verilator's runtime, not the harness) compile
  # without ASan/UBSan instrumentation: GCC 12 at -O1 spends 100x longer on an instrumented
  # generated file (one 2.3 MB file of Vsnpu_top: 304 s of CPU against 2.9 s uninstrumented, 15 s
  # instrumented at -O0), which made the two models most of CI's ASan stage, and at -O0 they
  # would run the RTL tests several times slower. What this gives up: checks inside code
  # Verilator generated from rtl/src (array indices there follow Verilog semantics, not C++'s);
  # every access the harness, the runtime and the rest of the suite make stays checked
  # (docs/robustness.md, "Sanitizers").
  set(_gen_opts ${_model_opts})
  if(SPIKENERF_SANITIZE)
    list(APPEND _gen_opts -fno-sanitize=all)
  endif()
  get_target_property(_rtl_srcs spikenerf_rtl SOURCES)
  foreach(_s ${_rtl_srcs})
    if(_s MATCHES "^${CMAKE_CURRENT_BINARY_DIR}/")
      set_source_files_properties(${_s} TARGET_DIRECTORY spikenerf_rtl PROPERTIES COMPILE_OPTIONS "${_gen_opts}")
    elseif(NOT _s MATCHES "^${CMAKE_CURRENT_SOURCE_DIR}/tb/")
      set_source_files_properties(${_s} TARGET_DIRECTORY spikenerf_rtl PROPERTIES COMPILE_OPTIONS "${_model_opts}")
    endif()
  endforeach()
  target_include_directories(spikenerf_rtl SYSTEM PUBLIC ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
  if(SPIKENERF_RTL_PGO)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      message(FATAL_ERROR "SPIKENERF_RTL_PGO needs GCC (the compiler is ${CMAKE_CXX_COMPILER_ID})")
    endif()
    # The training executable: the same sources (model, Verilator runtime, harness) compiled
    # with -fprofile-generate, plus rtl/pgo/train_main.cpp. GCC names each profile after the
    # object's path, so the profiles of spikenerf_rtl_train.dir are renamed to spikenerf_rtl.dir.
    set(_pgo_gen ${CMAKE_CURRENT_BINARY_DIR}/pgo/gen)
    set(_train_srcs ${CMAKE_CURRENT_SOURCE_DIR}/pgo/train_main.cpp)
    foreach(_s ${_rtl_srcs})
      if(_s MATCHES "\\.cpp$")
        list(APPEND _train_srcs ${_s})
      endif()
    endforeach()
    add_executable(spikenerf_rtl_train ${_train_srcs})
    target_include_directories(spikenerf_rtl_train PRIVATE $<TARGET_PROPERTY:spikenerf_rtl,INCLUDE_DIRECTORIES>)
    target_include_directories(spikenerf_rtl_train SYSTEM PRIVATE ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
    target_compile_definitions(spikenerf_rtl_train PRIVATE $<TARGET_PROPERTY:spikenerf_rtl,COMPILE_DEFINITIONS>)
    target_link_libraries(spikenerf_rtl_train PRIVATE spikenerf::sim_common spikenerf::arch spikenerf::compiler_isa)
    target_compile_options(spikenerf_rtl_train PRIVATE -fprofile-generate=${_pgo_gen} -fprofile-update=single)
    target_link_options(spikenerf_rtl_train PRIVATE -fprofile-generate=${_pgo_gen})
    set(_stamp ${CMAKE_CURRENT_BINARY_DIR}/pgo/use.stamp)
    add_custom_command(OUTPUT ${_stamp} ${_pgo_use}/profile.h
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${_pgo_gen} ${_pgo_use}
      COMMAND spikenerf_rtl_train
      COMMAND ${CMAKE_COMMAND} -DGEN=${_pgo_gen} -DUSE=${_pgo_use} -P ${CMAKE_CURRENT_SOURCE_DIR}/pgo/rename_profiles.cmake
      COMMAND ${CMAKE_COMMAND} -E touch ${_pgo_use}/profile.h
      COMMAND ${CMAKE_COMMAND} -E touch ${_stamp}
      DEPENDS spikenerf_rtl_train ${CMAKE_CURRENT_SOURCE_DIR}/pgo/rename_profiles.cmake
      WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
      COMMENT "Training the verilated model's profile (SPIKENERF_RTL_PGO)" VERBATIM)
    add_custom_target(spikenerf_rtl_profile DEPENDS ${_stamp})
    # Every object of spikenerf_rtl is compiled after the training in the same build; code the
    # training did not reach is optimised as without a profile (-fprofile-partial-training).
    add_dependencies(spikenerf_rtl spikenerf_rtl_profile)
  endif()
else()
  add_library(spikenerf_rtl INTERFACE)
  target_link_libraries(spikenerf_rtl INTERFACE spikenerf::sim_common)
endif()
add_library(spikenerf::rtl ALIAS spikenerf_rtl)
