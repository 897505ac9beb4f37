# A project of a library user's: built against an installed heliodrone with find_package, so the
# exported target, the namespaced headers and the public dependencies are what a user gets.
cmake_minimum_required(VERSION 3.25)
project(heliodrone_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(heliodrone 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE heliodrone::heliodrone)
# The library snippet of docs/library.md, extracted by run.sh: it must compile and run as printed.
if(DEFINED LIBRARY_SNIPPET)
  add_executable(library_snippet ${LIBRARY_SNIPPET})
  target_link_libraries(library_snippet PRIVATE heliodrone::heliodrone)
endif()
