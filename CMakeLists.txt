cmake_minimum_required(VERSION 3.25)
project(sonoservo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SONOSERVO_WERROR "Treat warnings as errors on project targets" ON)
option(SONOSERVO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SONOSERVO_FUZZ "Build only the protocol library and libFuzzer targets (needs clang)" OFF)
option(SONOSERVO_TESTS "Build unit, integration tests and benchmarks" ON)

find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium>=1.0.18)

# Sanitizer and fuzzer instrumentation, shared by every project target.
add_library(sonoservo_instrument INTERFACE)
if(SONOSERVO_SANITIZE)
  target_compile_options(sonoservo_instrument INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sonoservo_instrument INTERFACE -fsanitize=address,undefined)
endif()
if(SONOSERVO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SONOSERVO_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  target_compile_options(sonoservo_instrument INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sonoservo_instrument INTERFACE -fsanitize=address,undefined)
endif()

# Warnings for tests, benches and fuzzers: strict, as errors.
add_library(sonoservo_test_flags INTERFACE)
target_compile_options(sonoservo_test_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(SONOSERVO_WERROR)
  target_compile_options(sonoservo_test_flags INTERFACE -Werror)
endif()
target_link_libraries(sonoservo_test_flags INTERFACE sonoservo_instrument)

# Warnings for the product code: stricter still (conversions, casts), as errors.
add_library(sonoservo_flags INTERFACE)
target_compile_options(sonoservo_flags INTERFACE
  -Wconversion -Wsign-conversion -Wold-style-cast -Wnon-virtual-dtor -Woverloaded-virtual
  -Wnull-dereference -Wformat=2 -Wimplicit-fallthrough)
target_link_libraries(sonoservo_flags INTERFACE sonoservo_test_flags)

add_subdirectory(protocol)

if(SONOSERVO_FUZZ)
  # The joint-bus parsers' fuzz targets need the pure bus libraries (and what they link).
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(yaml-cpp REQUIRED)
  foreach(module motion kinematics board can canopen)
    add_subdirectory(firmware/src/${module})
  endforeach()
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
add_subdirectory(firmware)
add_subdirectory(host)

if(SONOSERVO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
