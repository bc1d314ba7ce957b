cmake_minimum_required(VERSION 3.25)
project(chaintune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CHAINTUNE_BUILD_TESTS "Build the unit tests" ON)
option(CHAINTUNE_BUILD_BENCH "Build the benchmarks" ON)
option(CHAINTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python package (python/): off under the sanitizers (the interpreter is not built with them).
option(CHAINTUNE_BUILD_PYTHON "Build the Python bindings (needs pybind11-dev)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# Designated initializers name only the fields they set (the options' field lists, figures);
# GCC 12 would warn about every one left at its default.
add_compile_options(-Wno-missing-field-initializers)
# No fused multiply-adds the source does not write: the lanes engine (compiled for FMA targets)
# and the scalar path (baseline x86-64) then round every operation alike, so with the same
# elementary functions they are bit-identical (tests/sim/lanes_test.cc).
add_compile_options(-ffp-contract=off)
# nlohmann-json's exceptions name the JSON path of a missing key or a wrong type ("(/worst_case)
# key 'sampled' not found"): `chaintune report` passes it on (one definition for every target).
add_compile_definitions(JSON_DIAGNOSTICS=1)
if(CHAINTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package (see README, "Dependencies").
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)                 # header-only: odeint
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(TBB REQUIRED)                       # oneTBB: batches of runs across cores
find_package(hwy REQUIRED)                       # Google Highway: the lanes engine's SIMD
# The tuner's searches: NLopt's C++ build (libnlopt-cxx-dev) installs its config under nlopt_cxx/.
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)

# Helper: one library target per module, with a namespaced alias (chaintune::<name>).
function(chaintune_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(chaintune_${name} ${M_SOURCES})
  add_library(chaintune::${name} ALIAS chaintune_${name})
  target_include_directories(chaintune_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(chaintune_${name} PUBLIC ${M_DEPS})
  # Position-independent: the Python extension links these static libraries.
  set_target_properties(chaintune_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

add_subdirectory(lib)
add_subdirectory(apps)

if(CHAINTUNE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CHAINTUNE_BUILD_PYTHON AND NOT CHAINTUNE_SANITIZE)
  add_subdirectory(python)
endif()
if(CHAINTUNE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
