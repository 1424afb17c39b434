cmake_minimum_required(VERSION 3.20)
project(stokes VERSION 0.1.0 LANGUAGES C CXX)

# stokes: a spectral renderer carrying polarisation and fluorescence, on OpenCL.
# Every dependency comes from Debian packages (see README.md / .ci/run).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(OpenCL REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_library(STB_LIBRARY NAMES stb REQUIRED)
find_path(STB_INCLUDE_DIR NAMES stb_image.h PATH_SUFFIXES stb REQUIRED)
find_package(embree 3 CONFIG QUIET)   # optional: only the traversal benchmark compares against it

# ---- fuzzing (scripts/fuzz.sh, docs/testing.md): a separate clang build of the scene and
# spectrum loaders with libFuzzer, ASan and UBSan, in its own build directory (build-fuzz).
# Only the loaders and the fuzz targets are built there; nothing else of the project.
option(STOKES_FUZZ "Build only the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(STOKES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STOKES_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++-15); "
      "the compiler is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(STOKES_FUZZ_SANITIZERS "-fsanitize=address,undefined" "-fno-sanitize-recover=undefined"
    "-fno-omit-frame-pointer" "-g")
  # The loaders: host/common, host/spectra, host/scene, and the BVH builder that runs on
  # what they load (no OpenCL, no film), instrumented for coverage (fuzzer-no-link) and
  # the sanitizers.
  file(GLOB STOKES_LOADER_SOURCES CONFIGURE_DEPENDS
    ${CMAKE_SOURCE_DIR}/host/common/*.cpp
    ${CMAKE_SOURCE_DIR}/host/spectra/*.cpp
    ${CMAKE_SOURCE_DIR}/host/scene/*.cpp
    ${CMAKE_SOURCE_DIR}/host/bvh/*.cpp)
  add_library(stokes_loader STATIC ${STOKES_LOADER_SOURCES})
  target_include_directories(stokes_loader PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}
    PRIVATE ${STB_INCLUDE_DIR})
  target_compile_definitions(stokes_loader PUBLIC STOKES_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    STOKES_VERSION="${PROJECT_VERSION}")
  get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(stokes_loader PRIVATE ${TINYGLTF_INCLUDE_DIRS})
  target_compile_options(stokes_loader PRIVATE -fsanitize=fuzzer-no-link ${STOKES_FUZZ_SANITIZERS})
  # (OpenEXR: the environment images the scene loader reads; threads: their colour fits)
  target_link_libraries(stokes_loader PUBLIC glm::glm nlohmann_json::nlohmann_json OpenEXR::OpenEXR Threads::Threads
    ${STB_LIBRARY})
  add_subdirectory(tests/fuzz)
  return()
endif()

string(TIMESTAMP STOKES_BUILD_DATE "%Y-%m-%d")
# The commit a build came from (stokes::git_commit(), host/common/version.h), refreshed at
# every build, not only at configure time.
set(STOKES_COMMIT_CPP ${CMAKE_BINARY_DIR}/generated/git_commit.cpp)
set(STOKES_COMMIT_SCRIPT ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${STOKES_COMMIT_CPP}
  -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake)
execute_process(COMMAND ${STOKES_COMMIT_SCRIPT})
add_custom_target(stokes_git_commit ALL COMMAND ${STOKES_COMMIT_SCRIPT} BYPRODUCTS ${STOKES_COMMIT_CPP}
  COMMENT "stokes: recording the commit")

# ---- the host library: everything but main() -------------------------------------------
file(GLOB STOKES_HOST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/host/common/*.cpp
  ${CMAKE_SOURCE_DIR}/host/spectra/*.cpp
  ${CMAKE_SOURCE_DIR}/host/scene/*.cpp
  ${CMAKE_SOURCE_DIR}/host/bvh/*.cpp
  ${CMAKE_SOURCE_DIR}/host/device/*.cpp
  ${CMAKE_SOURCE_DIR}/host/render/*.cpp
  ${CMAKE_SOURCE_DIR}/host/film/*.cpp)
add_library(stokes_core STATIC ${STOKES_HOST_SOURCES} ${STOKES_COMMIT_CPP})
add_dependencies(stokes_core stokes_git_commit)
target_include_directories(stokes_core PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}
  PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(stokes_core PUBLIC
  CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_TARGET_OPENCL_VERSION=120
  CL_HPP_ENABLE_EXCEPTIONS
  STOKES_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  STOKES_VERSION="${PROJECT_VERSION}")
target_link_libraries(stokes_core PUBLIC OpenCL::OpenCL glm::glm OpenEXR::OpenEXR Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json ${STB_LIBRARY})
# tinygltf: the Debian header, compiled once in host/scene/tinygltf_impl.cpp (with the
# options of host/scene/tinygltf_config.h), so its shared library is not linked.
get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(stokes_core PRIVATE ${TINYGLTF_INCLUDE_DIRS})
target_compile_options(stokes_core PRIVATE -Wall -Wextra)

# ---- the command ---------------------------------------------------------------------------
file(GLOB STOKES_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cli/*.cpp)
add_executable(stokes ${STOKES_CLI_SOURCES})
target_link_libraries(stokes PRIVATE stokes_core)
target_compile_options(stokes PRIVATE -Wall -Wextra)

# ---- install: the command, its kernels and data (found next to bin/ as share/stokes, see
# host/common/paths.cpp) -----------------------------------------------------------------------
include(GNUInstallDirs)
install(TARGETS stokes RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/kernels/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stokes/kernels)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stokes/data)

# ---- benchmarks ----------------------------------------------------------------------------
add_executable(bench_traversal bench/bench_traversal.cpp)
target_link_libraries(bench_traversal PRIVATE stokes_core nlohmann_json::nlohmann_json)
if(embree_FOUND)
  target_compile_definitions(bench_traversal PRIVATE STOKES_HAVE_EMBREE=1)
  target_link_libraries(bench_traversal PRIVATE embree)
  message(STATUS "Embree found: the traversal benchmark compares against it")
endif()

add_library(stokes_bench STATIC bench/render_run.cpp)
target_link_libraries(stokes_bench PUBLIC stokes_core nlohmann_json::nlohmann_json)
add_executable(bench_render bench/bench_render.cpp)
target_link_libraries(bench_render PRIVATE stokes_bench)
add_executable(bench_report bench/bench_report.cpp)
target_link_libraries(bench_report PRIVATE stokes_bench)
# two stokes EXR images, channel by channel: mean difference against its standard error
add_executable(compare_renders bench/compare_renders.cpp)
target_link_libraries(compare_renders PRIVATE OpenEXR::OpenEXR nlohmann_json::nlohmann_json)

# ---- tests ---------------------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
