# One GoogleTest executable per tests/*_test.cpp; every test case is its own ctest entry
# so ctest -j runs them in parallel.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB STOKES_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STOKES_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE stokes_core GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    STOKES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    STOKES_CLI_PATH="$<TARGET_FILE:stokes>")
  add_dependencies(${name} stokes)
  # LABELS: the executable, so a script can run all of one executable's cases (ctest -L)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${name})
endforeach()
