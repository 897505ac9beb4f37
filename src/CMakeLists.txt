# One library holds every concept folder; the program is a thin CLI over it.
# Each folder under src/ is one concept; sources are picked up by folder.
set(HELIODRONE_CONCEPTS core physics catalog model propulsion formulation sweep nlp bnb design jobs
    fieldsim field report pareto sensitivity batch synth validation)

set(lib_sources)
foreach(concept ${HELIODRONE_CONCEPTS})
  file(GLOB concept_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/*.cpp)
  list(APPEND lib_sources ${concept_sources})
endforeach()

# The Bonmin peer baseline lives in its own folder and is built only when Bonmin is found.
if(BONMIN_FOUND)
  file(GLOB bonmin_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bonmin/*.cpp)
  list(APPEND lib_sources ${bonmin_sources})
endif()

# The library's objects are compiled once, with hidden visibility, and go into two libraries:
# - heliodrone::heliodrone (heliodrone_lib), the shared library that is installed. What it links
#   privately (Ipopt, NLopt, SuiteSparse, Bonmin, fmt, pagmo) stays out of a consumer's link line,
#   and it exports only what the public headers mark HELIODRONE_EXPORT (the generated
#   heliodrone/export.hpp): the entry points of heliodrone/heliodrone.hpp.
# - heliodrone_internal, a static library of the same objects for the program, the tests, the
#   benchmarks and the Python module, which also reach the internals.
add_library(heliodrone_objects OBJECT ${lib_sources})
set_target_properties(heliodrone_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)

# heliodrone/config.hpp (version, optional features) and heliodrone/export.hpp, generated.
set(HELIODRONE_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
set(HELIODRONE_HAVE_BONMIN ${BONMIN_FOUND})
set(HELIODRONE_HAVE_MPI ${MPI_CXX_FOUND})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/config.hpp.in ${HELIODRONE_GENERATED_DIR}/heliodrone/config.hpp @ONLY)
include(GenerateExportHeader)
generate_export_header(heliodrone_objects BASE_NAME heliodrone
                       EXPORT_FILE_NAME ${HELIODRONE_GENERATED_DIR}/heliodrone/export.hpp)

target_include_directories(heliodrone_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${HELIODRONE_GENERATED_DIR}>)
# Public headers expose toml++ (core/toml_reader.hpp, through the formulation) and nlohmann-json
# (results' to_json).
target_link_libraries(heliodrone_objects
  PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
         PkgConfig::IPOPT NLopt::nlopt_cxx fmt::fmt Eigen3::Eigen Pagmo::pagmo ${HELIODRONE_SUITESPARSE_TARGETS})
if(BONMIN_FOUND)
  target_link_libraries(heliodrone_objects PUBLIC PkgConfig::BONMIN)
endif()
# The batch (src/batch/): SHA-256 provenance, distribution quantiles, the MPI path when found.
target_link_libraries(heliodrone_objects PUBLIC OpenSSL::Crypto Boost::headers)
if(MPI_CXX_FOUND)
  target_link_libraries(heliodrone_objects PUBLIC MPI::MPI_CXX)
endif()

# toml++ and nlohmann-json each preprocess to some 100 000 lines, and most of the library's
# translation units include both (through the formulation's and the jobs' headers): parsed once.
if(HELIODRONE_PCH)
  target_precompile_headers(heliodrone_objects PRIVATE <toml++/toml.h> <nlohmann/json.hpp> <fmt/format.h>
                            <algorithm> <functional> <map> <memory> <optional> <string> <vector>)
endif()

add_library(heliodrone_internal STATIC)
target_link_libraries(heliodrone_internal PUBLIC heliodrone_objects)

add_library(heliodrone_lib SHARED)
add_library(heliodrone::heliodrone ALIAS heliodrone_lib)
target_link_libraries(heliodrone_lib PRIVATE heliodrone_objects
                                     PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
set_target_properties(heliodrone_lib PROPERTIES OUTPUT_NAME heliodrone EXPORT_NAME heliodrone
                                                VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(heliodrone_lib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${HELIODRONE_GENERATED_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(heliodrone ${cli_sources})
target_link_libraries(heliodrone PRIVATE heliodrone_internal CLI11::CLI11 fmt::fmt)
# Source tree root, so the program finds catalog/ and formulations/ when run from elsewhere.
target_compile_definitions(heliodrone PRIVATE HELIODRONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The Python module (`import heliodrone`), built into build/python/ when pybind11 is found.
if(pybind11_FOUND)
  pybind11_add_module(heliodrone_python ${CMAKE_CURRENT_SOURCE_DIR}/python/heliodrone_module.cpp)
  set_target_properties(heliodrone_python PROPERTIES OUTPUT_NAME heliodrone
                                                     LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(heliodrone_python PRIVATE heliodrone_internal fmt::fmt)
  # Installed where Debian's python3 looks (PREFIX/lib/python3/dist-packages), finding the
  # installed library relative to itself, whatever the prefix given to cmake --install.
  set(HELIODRONE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
      "where cmake --install puts the Python module, relative to the prefix")
  set_target_properties(heliodrone_python PROPERTIES INSTALL_RPATH "$ORIGIN/../../../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS heliodrone_python LIBRARY DESTINATION ${HELIODRONE_PYTHON_INSTALL_DIR})
endif()

install(TARGETS heliodrone_lib EXPORT heliodroneTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS heliodrone RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The public headers: heliodrone.hpp and every project header it reaches through its includes
# (cmake/PublicHeaders.cmake); the rest are internals and are not installed.
include(${PROJECT_SOURCE_DIR}/cmake/PublicHeaders.cmake)
heliodrone_public_headers(${CMAKE_CURRENT_SOURCE_DIR} heliodrone.hpp public_headers)
foreach(header ${public_headers})
  get_filename_component(header_dir ${header} DIRECTORY)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/heliodrone/${header_dir})
endforeach()
install(FILES ${HELIODRONE_GENERATED_DIR}/heliodrone/config.hpp ${HELIODRONE_GENERATED_DIR}/heliodrone/export.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/heliodrone)
install(EXPORT heliodroneTargets NAMESPACE heliodrone:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/heliodroneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
