# libFuzzer targets (configured by STOKES_FUZZ=ON in the top-level CMakeLists.txt, clang only).
# One executable per fuzz_*.cpp; scripts/fuzz.sh builds and runs them (docs/testing.md).
file(GLOB STOKES_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${STOKES_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${STOKES_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${STOKES_FUZZ_SANITIZERS})
  target_link_libraries(${name} PRIVATE stokes_loader)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
