# Benchmarks compare solvers side by side; see benchmarks/README.md. Not part of the test suite.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE heliodrone_internal fmt::fmt benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE HELIODRONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The NSGA-II peer of the Pareto fronts (pagmo2, linked dynamically: cmake/Dependencies.cmake).
target_link_libraries(pareto_benchmark PRIVATE Pagmo::pagmo)
