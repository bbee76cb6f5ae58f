# libFuzzer targets (issue 9), built only with -DSPIKENERF_FUZZ=ON and clang:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DSPIKENERF_FUZZ=ON -DSPIKENERF_NATIVE=OFF
# Each target feeds arbitrary bytes to one reader; the reader may only ever throw
# spikenerf::Error. scripts/fuzz runs them for longer; ctest -L fuzz runs each for ~30 s.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPIKENERF_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14")
endif()

# The library units the readers live in were created before this folder is added, so the
# coverage and sanitizer flags are applied to them here, per target, instead of globally.
# _GLIBCXX_ASSERTIONS turns an out-of-range std::vector/string index into an abort that the
# fuzzer sees even when it stays inside the allocation (ASan alone would miss it).
set(SPIKENERF_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(folder workloads arch compiler sim reports)
  get_property(units GLOBAL PROPERTY spikenerf_${folder}_units)
  foreach(u ${units})
    get_target_property(real ${u} ALIASED_TARGET)
    get_target_property(type ${real} TYPE)
    if(type STREQUAL "STATIC_LIBRARY")
      target_compile_options(${real} PRIVATE -fsanitize=fuzzer-no-link ${SPIKENERF_FUZZ_SAN})
      target_compile_definitions(${real} PRIVATE _GLIBCXX_ASSERTIONS)
    endif()
  endforeach()
endforeach()
# Executables elsewhere in this build link the instrumented units, so they get the same
# sanitizers: the test suites built here are an ASan+UBSan (clang) build of them as well.
foreach(dir cli tests)
  get_property(exes DIRECTORY ${SPIKENERF_SOURCE_DIR}/${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(e ${exes})
    get_target_property(type ${e} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_compile_options(${e} PRIVATE ${SPIKENERF_FUZZ_SAN})
      target_link_options(${e} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
    endif()
  endforeach()
endforeach()

set(SPIKENERF_FUZZ_SECONDS 30 CACHE STRING "Seconds per fuzz target in ctest -L fuzz")

# spikenerf_fuzz(NAME LINKS ...): fuzz_<name> from <name>.cpp, seeds in corpus/<name>/,
# optional dictionary <name>.dict.
function(spikenerf_fuzz name)
  cmake_parse_arguments(ARG "" "" "LINKS" ${ARGN})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LINKS})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SPIKENERF_FUZZ_SAN})
  target_compile_definitions(fuzz_${name} PRIVATE _GLIBCXX_ASSERTIONS)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(dict "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
  endif()
  # New inputs go to a scratch corpus in the build folder; the committed seeds stay read-only.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz_${name}
    COMMAND fuzz_${name} -max_total_time=${SPIKENERF_FUZZ_SECONDS} -timeout=60 -rss_limit_mb=2048
            -max_len=65536 ${dict} -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${name}-
            ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

spikenerf_fuzz(safetensors LINKS spikenerf::workloads_io)
spikenerf_fuzz(program LINKS spikenerf::compiler_isa spikenerf::sim_golden)
spikenerf_fuzz(arch LINKS spikenerf::arch_src)
spikenerf_fuzz(dataset LINKS spikenerf::workloads_dataset)
spikenerf_fuzz(onnx LINKS spikenerf::compiler_frontends)
