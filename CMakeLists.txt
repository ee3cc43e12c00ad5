# arfluid — real-time AR fluid simulation (Fujisawa & Kato 2009, and far past it).
#
# Two ways to build the same tree:
#   full       (default): every stage, the app, tests and benchmarks; needs the
#              Debian packages listed in docs/design.md.
#   core-only  (-DARFLUID_CORE_ONLY=ON): runtime + sim + mesh + cuda, their tests
#              and benchmarks, and the `arfluid` commands that need neither
#              OpenCV nor Vulkan (sim, mesh, bench runtime|pipeline|sim|mesh),
#              with only a compiler, CMake, optionally CUDA, and header/source
#              folders under ARFLUID_DEPS_DIR (eigen/, concurrentqueue/,
#              googletest/, cli11/, optionally benchmark/). This is the build
#              used on GPU machines that have none of Debian's -dev packages.
#
# ARFLUID_COMPONENTS narrows a build to some stages (sanitizer builds use it).
cmake_minimum_required(VERSION 3.24)

# nvcc lives in CUDA's usual install folder, which is not always on PATH.
if(NOT DEFINED CMAKE_CUDA_COMPILER AND NOT DEFINED ENV{CUDACXX} AND EXISTS /usr/local/cuda/bin/nvcc)
  set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc CACHE FILEPATH "CUDA compiler")
endif()

project(arfluid VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ARFLUID_CORE_ONLY "Build only runtime, sim, mesh and cuda (no OpenCV, Vulkan, app)" OFF)
set(ARFLUID_CUDA AUTO CACHE STRING "Build the CUDA backend: ON, OFF or AUTO (when nvcc is found)")
set(ARFLUID_DEPS_DIR "" CACHE PATH "Core-only builds: folder holding eigen/, concurrentqueue/, googletest/ [, benchmark/]")
set(ARFLUID_SANITIZE "" CACHE STRING "Sanitizer build: thread, or address (with undefined)")
option(ARFLUID_BENCHMARKS "Build the Google Benchmark executables" ON)
option(ARFLUID_TESTS "Build the tests" ON)
if(ARFLUID_CORE_ONLY)
  set(_default_components runtime sim mesh cuda)
  if(EXISTS "${ARFLUID_DEPS_DIR}/cli11/CLI/CLI.hpp")
    list(APPEND _default_components app)
  endif()
else()
  set(_default_components runtime sim mesh cuda capture tracking render live app)
endif()
set(ARFLUID_COMPONENTS "${_default_components}" CACHE STRING "Stages to build (subset of: runtime sim mesh cuda capture tracking render live app)")

# The full app needs the live pipeline (caches from before it existed lack it).
if(NOT ARFLUID_CORE_ONLY AND "app" IN_LIST ARFLUID_COMPONENTS AND NOT "live" IN_LIST ARFLUID_COMPONENTS)
  list(APPEND ARFLUID_COMPONENTS live)
endif()

function(arfluid_has component out)
  if(component IN_LIST ARFLUID_COMPONENTS)
    set(${out} ON PARENT_SCOPE)
  else()
    set(${out} OFF PARENT_SCOPE)
  endif()
endfunction()

# ---- warnings and sanitizers ------------------------------------------------
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
# Unity builds (the sanitizer stages of scripts/test.sh) #include each .cpp into one
# file, so GCC takes a test fixture in an anonymous namespace for one in a header.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wno-subobject-linkage>)
endif()
if(ARFLUID_SANITIZE STREQUAL "thread")
  # -Wno-tsan: moodycamel uses std::atomic_thread_fence, which TSan cannot model; the
  # runtime tests carry the suppressions that go with it.
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=thread> $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer> $<$<COMPILE_LANGUAGE:CXX>:-Wno-tsan>)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(ARFLUID_TSAN=1)
elseif(ARFLUID_SANITIZE STREQUAL "address")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=address,undefined>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=undefined>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer>)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(ARFLUID_ASAN=1)
elseif(NOT ARFLUID_SANITIZE STREQUAL "")
  message(FATAL_ERROR "ARFLUID_SANITIZE must be empty, 'thread' or 'address', not '${ARFLUID_SANITIZE}'")
endif()

# ---- dependencies -------------------------------------------------------------
find_package(Threads REQUIRED)
if(ARFLUID_CORE_ONLY)
  if(NOT ARFLUID_DEPS_DIR OR NOT EXISTS "${ARFLUID_DEPS_DIR}/eigen/Eigen/Core")
    message(FATAL_ERROR "ARFLUID_CORE_ONLY needs ARFLUID_DEPS_DIR with eigen/Eigen/Core (see scripts/pack-core-deps.sh); got '${ARFLUID_DEPS_DIR}'")
  endif()
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  target_include_directories(Eigen3::Eigen SYSTEM INTERFACE "${ARFLUID_DEPS_DIR}/eigen")
  set(ARFLUID_MOODYCAMEL_DIR "${ARFLUID_DEPS_DIR}")
  if(ARFLUID_TESTS)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory("${ARFLUID_DEPS_DIR}/googletest" "${CMAKE_BINARY_DIR}/googletest" EXCLUDE_FROM_ALL SYSTEM)
    if(NOT TARGET GTest::gtest)
      add_library(GTest::gtest ALIAS gtest)
      add_library(GTest::gtest_main ALIAS gtest_main)
    endif()
  endif()
  if("app" IN_LIST ARFLUID_COMPONENTS)
    add_library(CLI11::CLI11 INTERFACE IMPORTED)
    target_include_directories(CLI11::CLI11 SYSTEM INTERFACE "${ARFLUID_DEPS_DIR}/cli11")
  endif()
  if(ARFLUID_BENCHMARKS AND EXISTS "${ARFLUID_DEPS_DIR}/benchmark/CMakeLists.txt")
    set(BENCHMARK_ENABLE_TESTING OFF CACHE BOOL "" FORCE)
    set(BENCHMARK_ENABLE_GTEST_TESTS OFF CACHE BOOL "" FORCE)
    add_subdirectory("${ARFLUID_DEPS_DIR}/benchmark" "${CMAKE_BINARY_DIR}/benchmark" EXCLUDE_FROM_ALL SYSTEM)
  elseif(ARFLUID_BENCHMARKS)
    find_package(benchmark QUIET)
  endif()
else()
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_path(ARFLUID_MOODYCAMEL_DIR concurrentqueue/concurrentqueue.h REQUIRED)
  if(ARFLUID_TESTS)
    find_package(GTest REQUIRED)
  endif()
  if(ARFLUID_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
endif()
add_library(moodycamel INTERFACE)
target_include_directories(moodycamel SYSTEM INTERFACE "${ARFLUID_MOODYCAMEL_DIR}")
if(NOT TARGET benchmark::benchmark)
  set(ARFLUID_BENCHMARKS OFF)
endif()

arfluid_has(cuda _want_cuda)
set(ARFLUID_HAVE_CUDA OFF)
if(_want_cuda AND NOT ARFLUID_CUDA STREQUAL "OFF" AND NOT ARFLUID_SANITIZE)
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      # Hopper (H100/H200) is what we run on; one architecture keeps CI's build short.
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(CMAKE_CUDA_STANDARD 17)  # CMake 3.25 knows no CUDA20 dialect for nvcc 13
    set(ARFLUID_HAVE_CUDA ON)
  elseif(ARFLUID_CUDA STREQUAL "ON")
    message(FATAL_ERROR "ARFLUID_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
message(STATUS "arfluid: components=${ARFLUID_COMPONENTS} cuda=${ARFLUID_HAVE_CUDA} sanitize='${ARFLUID_SANITIZE}' benchmarks=${ARFLUID_BENCHMARKS}")

if(NOT ARFLUID_CORE_ONLY)
  arfluid_has(capture _c)
  arfluid_has(tracking _t)
  arfluid_has(app _a)
  arfluid_has(render _r)
  arfluid_has(live _l)
  if(_c OR _t OR _a OR _r OR _l)
    find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
  endif()
  if(_r OR _a)
    find_package(Vulkan REQUIRED COMPONENTS glslc)
    find_package(glfw3 3.3 REQUIRED)
  endif()
  if(_a)
    find_package(CLI11 REQUIRED)
  endif()
  if(ARFLUID_TESTS)
    find_package(nlohmann_json 3 REQUIRED)
  endif()
endif()

# ---- helpers for stage folders -----------------------------------------------
if(ARFLUID_TESTS)
  enable_testing()
endif()

# arfluid_add_test(NAME name SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# One executable per test file group; ctest runs it as one test. Tests find the
# files they read (calib/, tests/data/) under $ARFLUID_SOURCE_DIR, the source tree.
function(arfluid_add_test)
  if(NOT ARFLUID_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "ARFLUID_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# arfluid_add_benchmark(NAME name SOURCES ... LIBS ...)
function(arfluid_add_benchmark)
  if(NOT ARFLUID_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} benchmark::benchmark)
endfunction()

# ---- the stages, in pipeline order -------------------------------------------
foreach(component runtime sim mesh cuda capture tracking render live app)
  arfluid_has(${component} _on)
  if(NOT _on)
    continue()
  endif()
  if(component STREQUAL "cuda")
    if(ARFLUID_HAVE_CUDA)
      add_subdirectory(cuda)
    endif()
  elseif(component STREQUAL "render")
    add_subdirectory(shaders)
    add_subdirectory(src/render)
  else()
    add_subdirectory(src/${component})
  endif()
endforeach()

arfluid_has(app _app)
if(_app AND NOT ARFLUID_CORE_ONLY)
  add_subdirectory(tests)
endif()
