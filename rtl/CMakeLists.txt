# The RTL target: rtl/src verilated into C++, plus the harness in rtl/tb that implements
# the sim backend interface. Until rtl/src has a top module this is an interface placeholder.
file(GLOB rtl_sv CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.sv)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/snpu_top.sv)
  file(GLOB tb_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tb/*.cpp)
  add_library(spikenerf_rtl STATIC ${tb_srcs})
  target_include_directories(spikenerf_rtl PUBLIC ${SPIKENERF_SOURCE_DIR})
  target_link_libraries(spikenerf_rtl PUBLIC spikenerf::sim_golden spikenerf::sim_common)
  list(FILTER rtl_sv EXCLUDE REGEX "snpu_pkg\\.sv$")
  verilate(spikenerf_rtl
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/snpu_pkg.sv ${rtl_sv} ${CMAKE_CURRENT_SOURCE_DIR}/snpu.vlt
    TOP_MODULE snpu_top PREFIX Vsnpu_top
    INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/src
    VERILATOR_ARGS -Wall -O3 --x-assign fast --x-initial fast)
else()
  add_library(spikenerf_rtl INTERFACE)
  target_link_libraries(spikenerf_rtl INTERFACE spikenerf::sim_common)
endif()
add_library(spikenerf::rtl ALIAS spikenerf_rtl)
