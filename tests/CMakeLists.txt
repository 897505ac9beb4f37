# tests/ mirrors src/: tests/<concept>/<name>_test.cpp. One binary, every test registered with CTest.
include(GoogleTest)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT BONMIN_FOUND)
  list(FILTER test_sources EXCLUDE REGEX "/bonmin/")
endif()
add_executable(heliodrone_tests ${test_sources})
target_include_directories(heliodrone_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(heliodrone_tests PRIVATE heliodrone_internal fmt::fmt GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(heliodrone_tests PRIVATE
  HELIODRONE_BINARY="$<TARGET_FILE:heliodrone>"
  HELIODRONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HELIODRONE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  HELIODRONE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(heliodrone_tests heliodrone)
if(HELIODRONE_PCH)
  target_precompile_headers(heliodrone_tests PRIVATE <gtest/gtest.h> <gmock/gmock.h> <toml++/toml.h>
                            <nlohmann/json.hpp> <fmt/format.h> <algorithm> <functional> <map> <memory> <optional>
                            <string> <vector>)
endif()
gtest_discover_tests(heliodrone_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# A library user's project built against the installed tree (find_package(heliodrone)).
# Left out of sanitizer builds: the consumer is built without the sanitizer runtime, which an
# instrumented library needs loaded first.
if(NOT HELIODRONE_SANITIZE)
add_test(NAME Library.AConsumerProjectBuildsAgainstTheInstalledTree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Library.AConsumerProjectBuildsAgainstTheInstalledTree PROPERTIES
  PASS_REGULAR_EXPRESSION "12\\.197[0-9]*\ntmotor-mn701s-kv135_tmotor-26x8\\.5_12s" TIMEOUT 300)
endif()

# The mutation fuzzer (tests/fuzz/README.md): a bounded run in the suite, longer ones by hand.
# Built with the tests, so a build of heliodrone_tests can run the whole of ctest.
add_executable(heliodrone_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/heliodrone_fuzz.cpp)
add_dependencies(heliodrone_tests heliodrone_fuzz)
set(HELIODRONE_FUZZ_CASES 500 CACHE STRING "Mutation-fuzz cases run by the test suite")
if(HELIODRONE_SANITIZE)
  set(fuzz_timeout_s 120)  # sanitized runs are several times slower
else()
  set(fuzz_timeout_s 30)
endif()
add_test(NAME Fuzz.MutatedFormulationsCataloguesAndLayouts
         COMMAND heliodrone_fuzz --program $<TARGET_FILE:heliodrone> --source ${PROJECT_SOURCE_DIR}
                 --cases ${HELIODRONE_FUZZ_CASES} --seed 1 --jobs 2 --timeout-s ${fuzz_timeout_s}
                 --out ${PROJECT_BINARY_DIR}/fuzz-failures)
# COST: started first, so its minute or more does not run alone at the end of a parallel ctest.
set_tests_properties(Fuzz.MutatedFormulationsCataloguesAndLayouts PROPERTIES TIMEOUT 900 COST 10000)

if(HELIODRONE_SANITIZE)
  add_subdirectory(sanitize)
endif()

# The Python module, tested from Python (tests/python/), when pybind11 was found.
if(TARGET heliodrone_python)
  add_dependencies(heliodrone_tests heliodrone_python)
  add_test(NAME Python.ModuleDesignAndBatch
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:heliodrone_python>
                   ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/heliodrone_module_test.py ${PROJECT_SOURCE_DIR}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(Python.ModuleDesignAndBatch PROPERTIES TIMEOUT 120)
endif()
