cmake_minimum_required(VERSION 3.25)
project(spikenerf VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# Debian's SystemC 2.3.4 is built for C++17; GNU extensions or C++20 break its ABI.
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SPIKENERF_SANITIZE "Build with ASan and UBSan" OFF)
option(SPIKENERF_NATIVE "Build with -march=native" ON)
option(SPIKENERF_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
# Same numbers on every build (issue 15): a*b + c is rounded twice, never fused into one FMA.
# GCC's default (-ffp-contract=fast) fuses whenever the target has FMA, so -march=native, a
# portable build and the sanitizer build would sample o + t·d, encode and calibrate
# differently, and the quantised inputs would differ. Code that wants a fused op says std::fma.
# tests/sim_golden/test_repro_build.cpp checks it against a committed reference.
add_compile_options(-ffp-contract=off)
# GCC 12's avx512fintrin.h initialises `__m512d __Y = __Y;` on purpose (an undefined vector);
# with Eigen's AVX-512 kernels inlined, -Wmaybe-uninitialized reports that idiom at every use
# (GCC PR 105593, fixed in GCC 13). It is a false positive in a system header, not our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(SPIKENERF_NATIVE)
  add_compile_options(-march=native)
endif()
if(SPIKENERF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)
find_package(verilator REQUIRED HINTS /usr/share/verilator)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4 even when OpenCV is not
# installed; we do not use OIIO's OpenCV interop, so drop the dangling path.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
list(FILTER _oiio_inc EXCLUDE REGEX "opencv")
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
find_package(benchmark QUIET)
find_package(Python3 COMPONENTS Interpreter)

message(STATUS "spikenerf configuration summary")
message(STATUS "  build type     : ${CMAKE_BUILD_TYPE} (sanitize=${SPIKENERF_SANITIZE}, native=${SPIKENERF_NATIVE})")
message(STATUS "  SystemC        : ${SYSTEMC_VERSION} (pkg-config)")
message(STATUS "  Verilator      : ${verilator_VERSION} (${VERILATOR_ROOT})")
message(STATUS "  Eigen3         : ${Eigen3_VERSION}")
message(STATUS "  fmt            : ${fmt_VERSION}")
message(STATUS "  OpenImageIO    : ${OpenImageIO_VERSION}")
message(STATUS "  GTest          : ${GTest_VERSION}")
message(STATUS "  yaml-cpp       : ${yaml-cpp_VERSION}")
message(STATUS "  CLI11          : ${CLI11_VERSION}")
message(STATUS "  nlohmann_json  : ${nlohmann_json_VERSION}")
message(STATUS "  protobuf       : ${Protobuf_VERSION}")
message(STATUS "  ONNX           : ${ONNX_FOUND}")
message(STATUS "  benchmark      : ${benchmark_FOUND}")
message(STATUS "  python3        : ${Python3_EXECUTABLE}")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SpikenerfLibrary)
include(GoogleTest)
enable_testing()
set(SPIKENERF_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Order follows the dependency table in docs/architecture.md: an arrow never points up.
add_subdirectory(workloads)
add_subdirectory(arch)
add_subdirectory(compiler)
add_subdirectory(sim)
# The verilated model and its harness are integer-only; they keep the flags without
# -ffp-contract=off (and so the compiler cache of the verilated C++).
get_directory_property(_host_opts COMPILE_OPTIONS)
set(_rtl_opts ${_host_opts})
list(REMOVE_ITEM _rtl_opts -ffp-contract=off)
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_rtl_opts}")
add_subdirectory(rtl)
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_host_opts}")
add_subdirectory(reports)
add_subdirectory(cli)
add_subdirectory(tests)
