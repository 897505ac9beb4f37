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

# A shared library, so what it links privately (Ipopt, NLopt, SuiteSparse, Bonmin, fmt) stays
# out of a consumer's link line. Exported as heliodrone::heliodrone; headers install under
# include/heliodrone/<concept>/ and include each other relatively (scripts/relative-includes.py).
add_library(heliodrone_lib SHARED ${lib_sources})
add_library(heliodrone::heliodrone ALIAS heliodrone_lib)
set_target_properties(heliodrone_lib PROPERTIES OUTPUT_NAME heliodrone EXPORT_NAME heliodrone
                                                VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(heliodrone_lib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Public headers expose toml++ (core/toml_reader.hpp) and nlohmann-json (results' to_json).
target_link_libraries(heliodrone_lib
  PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::IPOPT NLopt::nlopt_cxx fmt::fmt Eigen3::Eigen Pagmo::pagmo ${HELIODRONE_SUITESPARSE_TARGETS})
if(BONMIN_FOUND)
  target_link_libraries(heliodrone_lib PRIVATE PkgConfig::BONMIN)
  target_compile_definitions(heliodrone_lib PUBLIC HELIODRONE_HAVE_BONMIN=1)
endif()
# The batch (src/batch/): SHA-256 provenance, distribution quantiles, the MPI path when found.
target_link_libraries(heliodrone_lib PRIVATE OpenSSL::Crypto Boost::headers)
target_compile_definitions(heliodrone_lib PRIVATE HELIODRONE_VERSION="${PROJECT_VERSION}")
if(MPI_CXX_FOUND)
  target_link_libraries(heliodrone_lib PRIVATE MPI::MPI_CXX)
  target_compile_definitions(heliodrone_lib PRIVATE HELIODRONE_HAVE_MPI=1)
endif()

# toml++ and nlohmann-json each preprocess to some 100 000 lines, and most of the library's
# translation units include both (through the problem's and the jobs' headers): parsed once.
if(HELIODRONE_PCH)
  target_precompile_headers(heliodrone_lib PRIVATE <toml++/toml.h> <nlohmann/json.hpp> <fmt/format.h>
                            <algorithm> <functional> <map> <memory> <optional> <string> <vector>)
endif()

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(heliodrone ${cli_sources})
target_link_libraries(heliodrone PRIVATE heliodrone_lib CLI11::CLI11 fmt::fmt)
# Source tree root, so the program finds catalog/ and formulations/ when run from elsewhere.
target_compile_definitions(heliodrone PRIVATE HELIODRONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The Python module (`import heliodrone`), built into build/python/ when pybind11 is found.
if(pybind11_FOUND)
  pybind11_add_module(heliodrone_python ${CMAKE_CURRENT_SOURCE_DIR}/python/heliodrone_module.cpp)
  set_target_properties(heliodrone_python PROPERTIES OUTPUT_NAME heliodrone
                                                     LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(heliodrone_python PRIVATE heliodrone_lib fmt::fmt)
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
foreach(concept ${HELIODRONE_CONCEPTS})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/heliodrone/${concept}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
if(BONMIN_FOUND)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/bonmin/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/heliodrone/bonmin
          FILES_MATCHING PATTERN "*.hpp")
endif()
install(EXPORT heliodroneTargets NAMESPACE heliodrone:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/heliodroneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/heliodroneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/heliodrone)
