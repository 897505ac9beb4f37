cmake_minimum_required(VERSION 3.25)
project(heliodrone VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
include(GNUInstallDirs)
# The installed program finds the installed library beside it.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

option(HELIODRONE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HELIODRONE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(HELIODRONE_BUILD_PYTHON "Build the Python module when pybind11 is found" ON)
option(HELIODRONE_PCH "Precompile the heavy third-party headers of the library and the tests" ON)
option(HELIODRONE_SANITIZE "Build with AddressSanitizer and UBSan (float-cast-overflow included); scripts/sanitize.sh" OFF)

include(cmake/Dependencies.cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
if(HELIODRONE_SANITIZE)
  # GCC's -fsanitize=undefined leaves out float-cast-overflow (a double too big for the integer
  # it is converted to), the defect class of the old cell keys and cycle counts fuzzing found:
  # named here.
  # No recovery: the first report ends the process, so a test or a fuzz case fails on it.
  set(heliodrone_sanitizers address,undefined,float-cast-overflow)
  add_compile_options(-fsanitize=${heliodrone_sanitizers} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${heliodrone_sanitizers})
endif()

add_subdirectory(src)
if(HELIODRONE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HELIODRONE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
