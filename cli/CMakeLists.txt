file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(spikenerf ${cli_srcs})
target_link_libraries(spikenerf PRIVATE spikenerf::reports spikenerf::rtl spikenerf::sim
  spikenerf::compiler spikenerf::arch spikenerf::workloads CLI11::CLI11 fmt::fmt Threads::Threads)
target_compile_definitions(spikenerf PRIVATE SPIKENERF_VERSION="${PROJECT_VERSION}")
target_include_directories(spikenerf PRIVATE ${SPIKENERF_GENERATED_DIR})
