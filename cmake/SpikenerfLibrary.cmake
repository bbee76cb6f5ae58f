# A top-level folder is one public target, spikenerf::<folder>, as DESIGN.md asks. Inside it,
# each subfolder is its own static library, spikenerf::<folder>_<sub>, so a unit that does not
# compile yet never blocks the build of another unit, and a test links only what it uses.

# spikenerf_unit(FOLDER SUB LINKS ...): a library from every .cpp under SUB. A subfolder with no
# sources yet becomes an INTERFACE target so dependants can link it.
function(spikenerf_unit folder sub)
  cmake_parse_arguments(ARG "" "" "LINKS" ${ARGN})
  set(t spikenerf_${folder}_${sub})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/*.cpp)
  if(srcs)
    add_library(${t} STATIC ${srcs})
    target_include_directories(${t} PUBLIC ${SPIKENERF_SOURCE_DIR} ${SPIKENERF_GENERATED_DIR})
    target_link_libraries(${t} PUBLIC ${ARG_LINKS})
  else()
    add_library(${t} INTERFACE)
    target_include_directories(${t} INTERFACE ${SPIKENERF_SOURCE_DIR} ${SPIKENERF_GENERATED_DIR})
    target_link_libraries(${t} INTERFACE ${ARG_LINKS})
  endif()
  add_library(spikenerf::${folder}_${sub} ALIAS ${t})
  set_property(GLOBAL APPEND PROPERTY spikenerf_${folder}_units spikenerf::${folder}_${sub})
endfunction()

# spikenerf_folder(FOLDER): the public folder target, linking every unit declared above.
function(spikenerf_folder folder)
  get_property(units GLOBAL PROPERTY spikenerf_${folder}_units)
  add_library(spikenerf_${folder} INTERFACE)
  target_link_libraries(spikenerf_${folder} INTERFACE ${units})
  add_library(spikenerf::${folder} ALIAS spikenerf_${folder})
endfunction()

# spikenerf_test(NAME DIR LINKS ...): one GoogleTest executable per test folder.
function(spikenerf_test name dir)
  cmake_parse_arguments(ARG "" "" "LINKS" ${ARGN})
  file(GLOB s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT s)
    return()
  endif()
  add_executable(test_${name} ${s})
  target_link_libraries(test_${name} PRIVATE ${ARG_LINKS} GTest::gtest GTest::gmock GTest::gtest_main Threads::Threads)
  target_include_directories(test_${name} PRIVATE ${SPIKENERF_GENERATED_DIR})
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()
