# Demonstrations that the sanitizer build catches the defect classes that fuzzing found in
# degenerate and malformed input (built and run only with HELIODRONE_SANITIZE): each program
# repeats one of the old defects, and its test passes when the sanitizer's report names it.
# The fixes themselves are tested in tests/field and tests/fieldsim; the suite and the fuzzer
# run under the same sanitizers (scripts/sanitize.sh).
foreach(demo signed_overflow float_cast_overflow heap_overflow)
  add_executable(${demo}_demo ${CMAKE_CURRENT_SOURCE_DIR}/${demo}_demo.cpp)
  add_dependencies(heliodrone_tests ${demo}_demo)
endforeach()
add_test(NAME Sanitize.ReportsTheOldCellKeyOverflow COMMAND signed_overflow_demo 9.3e9)
add_test(NAME Sanitize.ReportsFloatToIntOverflowOfCoordinatesAndCycles COMMAND float_cast_overflow_demo 1e300 6e-7)
add_test(NAME Sanitize.ReportsAWriteBeyondThePodVector COMMAND heap_overflow_demo 2 2)
set_tests_properties(Sanitize.ReportsTheOldCellKeyOverflow PROPERTIES
  PASS_REGULAR_EXPRESSION "runtime error: signed integer overflow")
set_tests_properties(Sanitize.ReportsFloatToIntOverflowOfCoordinatesAndCycles PROPERTIES
  PASS_REGULAR_EXPRESSION "runtime error: .* is outside the range of representable values")
set_tests_properties(Sanitize.ReportsAWriteBeyondThePodVector PROPERTIES
  PASS_REGULAR_EXPRESSION "AddressSanitizer: heap-buffer-overflow")
