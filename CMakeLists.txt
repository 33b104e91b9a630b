cmake_minimum_required(VERSION 3.25)
project(flexmill VERSION 0.1.0 LANGUAGES C)

# The pipeline, one folder per stage, one static library per folder:
#   base/       errors, atomic outputs, JSON, strict YAML, SE(3) (fmbase)
#   generator/  robot topology -> specialised C (fmgen)
#   templates/  the skeleton of every generated file (embedded in fmgen)
#   generated/  the committed output for the shipped models
#   runtime/    load, mill, job, millrun, traj, ... (one library each,
#               runtime/CMakeLists.txt) and the `flexmill` executable
# Each library links only the layers below it.

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)
# what users build: Release unless told otherwise (scripts/test.sh tests
# Release, and RelWithDebInfo under the sanitizers)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING
      "Debug, Release, RelWithDebInfo or MinSizeRel" FORCE)
endif()

option(FM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FM_TSAN "Build with ThreadSanitizer (not together with FM_SANITIZE)" OFF)
# a developer and CI setting (scripts/test.sh turns it on): a user's newer
# compiler may warn where ours does not, which must not break their build
option(FM_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
if(FM_WERROR)
  add_compile_options(-Werror)
endif()
if(FM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FM_TSAN)
  if(FM_SANITIZE)
    message(FATAL_ERROR "FM_TSAN and FM_SANITIZE exclude each other")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# what the benchmarks and `flexmill --version` report they were built with
string(TOUPPER "${CMAKE_BUILD_TYPE}" FM_BUILD_TYPE_UC)
string(STRIP "${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${FM_BUILD_TYPE_UC}}" FM_BUILD_FLAGS)
set(FM_BUILD_INFO FM_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
    FM_BUILD_FLAGS="${FM_BUILD_FLAGS}$<$<BOOL:${FM_SANITIZE}>: -fsanitize=address,undefined>$<$<BOOL:${FM_TSAN}>: -fsanitize=thread>"
    FM_BUILD_CC="${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION}")

#---- dependencies: Debian packages only (scripts/setup.sh installs them) ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_package(LibXml2 REQUIRED)
find_package(LAPACK REQUIRED)
# libtcc ships neither pkg-config nor a CMake module
find_path(TCC_INCLUDE_DIR libtcc.h REQUIRED)
find_library(TCC_LIBRARY NAMES libtcc.a tcc REQUIRED)
# runtime pieces of in-memory compilation (from the `tcc` package)
find_path(TCC_LIB_DIR libtcc1.a PATHS /usr/lib/x86_64-linux-gnu/tcc
          /usr/lib/tcc /usr/local/lib/tcc NO_DEFAULT_PATH REQUIRED)
set(TCC_LIB_DIR "${TCC_LIB_DIR}" CACHE PATH "libtcc1.a and tcc's include/")

enable_testing()

add_subdirectory(base)
add_subdirectory(generator)
add_subdirectory(runtime)
add_subdirectory(tests)
add_subdirectory(bench)
# install rules, libflexmill.a, flexmill.pc and the CMake package
include(cmake/package.cmake)
