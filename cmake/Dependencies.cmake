# Every dependency is a Debian package. See README.md ("Dependencies") for why each is here.

find_package(PkgConfig REQUIRED)

# Ipopt 3.11 ships a pkg-config file only.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# libnlopt-cxx-dev installs its CMake config under cmake/nlopt_cxx/ with the file name of the C
# library's (NLoptConfig.cmake), so point find_package at that folder.
find_package(NLopt CONFIG REQUIRED
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)  # NLopt::nlopt_cxx
find_package(Eigen3 3.4 CONFIG REQUIRED)     # Eigen3::Eigen
find_package(tomlplusplus CONFIG REQUIRED)   # tomlplusplus::tomlplusplus
find_package(CLI11 CONFIG REQUIRED)          # CLI11::CLI11
find_package(nlohmann_json CONFIG REQUIRED)  # nlohmann_json::nlohmann_json
find_package(fmt CONFIG REQUIRED)            # fmt::fmt

# SuiteSparse 5.12 on Debian has no CMake or pkg-config files: find the LGPL parts by hand.
# (UMFPACK and CHOLMOD's Supernodal module are GPL and must not be linked with EPL Ipopt.)
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
set(HELIODRONE_SUITESPARSE_TARGETS)
foreach(lib klu btf amd colamd ldl suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY NAMES ${lib} REQUIRED)
  add_library(SuiteSparse::${lib} UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::${lib} PROPERTIES
    IMPORTED_LOCATION "${SUITESPARSE_${lib}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SUITESPARSE_INCLUDE_DIR}")
  list(APPEND HELIODRONE_SUITESPARSE_TARGETS SuiteSparse::${lib})
endforeach()

# pagmo2 (LGPL-3.0/GPL-3.0 dual; used under the LGPL): the Pareto fronts' hypervolume (hv2d/hv3d)
# and the NSGA-II peer baseline of benchmarks/pareto_benchmark.cpp. Linked dynamically, as the LGPL
# asks of an Apache-2.0 program: the imported target is Debian's shared libpagmo.so.8.
find_package(pagmo CONFIG REQUIRED)          # Pagmo::pagmo

# Bonmin is the peer baseline: optional, built when found.
pkg_check_modules(BONMIN IMPORTED_TARGET bonmin)

# OpenMPI for batch runs across machines: optional (HELIODRONE_HAVE_MPI in src/batch/batch_mpi.cpp).
find_package(MPI COMPONENTS CXX QUIET)

# OpenSSL's libcrypto: SHA-256 of the files behind every batch record (provenance).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # OpenSSL::Crypto
# Boost.Math (header-only): quantiles of the batch study's distributions.
find_package(Boost 1.74 REQUIRED)                 # Boost::headers

# pybind11 for the Python module (src/python/): optional, built when found (and wanted).
if(HELIODRONE_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()

if(HELIODRONE_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(HELIODRONE_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()
