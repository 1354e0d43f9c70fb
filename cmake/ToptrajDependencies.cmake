# Every dependency is a Debian package; a missing one stops configure with the package to install.
macro(toptraj_require found package_name what)
  if(NOT ${found})
    message(FATAL_ERROR "toptraj needs ${what}: install the Debian package '${package_name}' "
                        "(or run scripts/setup.sh)")
  endif()
endmacro()

find_package(Threads REQUIRED)

find_package(Eigen3 3.4 QUIET NO_MODULE)
toptraj_require(Eigen3_FOUND libeigen3-dev "Eigen 3.4")

find_package(PkgConfig QUIET)
toptraj_require(PKG_CONFIG_FOUND pkg-config "pkg-config")
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
toptraj_require(IPOPT_FOUND coinor-libipopt-dev "Ipopt (pkg-config 'ipopt')")

find_package(NLopt QUIET CONFIG)
toptraj_require(NLopt_FOUND libnlopt-cxx-dev "NLopt")

find_package(nlohmann_json 3 QUIET CONFIG)
toptraj_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

find_package(CLI11 QUIET CONFIG)
toptraj_require(CLI11_FOUND libcli11-dev "CLI11")

# SuiteSparse 5.12 ships no CMake config: headers under suitesparse/, libraries by name.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(UMFPACK_LIBRARY umfpack)
find_library(AMD_LIBRARY amd)
find_library(COLAMD_LIBRARY colamd)
find_library(CAMD_LIBRARY camd)
find_library(LDL_LIBRARY ldl)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
set(SUITESPARSE_FOUND TRUE)
foreach(var SUITESPARSE_INCLUDE_DIR CHOLMOD_LIBRARY UMFPACK_LIBRARY AMD_LIBRARY COLAMD_LIBRARY CAMD_LIBRARY LDL_LIBRARY
            SUITESPARSECONFIG_LIBRARY)
  if(NOT ${var})
    set(SUITESPARSE_FOUND FALSE)
  endif()
endforeach()
toptraj_require(SUITESPARSE_FOUND libsuitesparse-dev "SuiteSparse (CHOLMOD, UMFPACK, CAMD, LDL)")
add_library(toptraj_suitesparse INTERFACE)
target_include_directories(toptraj_suitesparse INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(toptraj_suitesparse INTERFACE
  ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${COLAMD_LIBRARY} ${CAMD_LIBRARY} ${LDL_LIBRARY}
  ${SUITESPARSECONFIG_LIBRARY})

if(TOPTRAJ_BUILD_TESTS)
  find_package(GTest QUIET CONFIG)
  toptraj_require(GTest_FOUND libgtest-dev "GoogleTest")
endif()
if(TOPTRAJ_BUILD_BENCHMARKS)
  find_package(benchmark QUIET CONFIG)
  toptraj_require(benchmark_FOUND libbenchmark-dev "Google Benchmark")
endif()

# The Python package (python/, issue 11): Debian's python3 with NumPy and pybind11. CMake is pointed at
# /usr/bin/python3 explicitly, because an interpreter earlier on PATH (pyenv, conda) has neither Debian's NumPy
# nor its headers; pass -DPython3_EXECUTABLE=... to build for another one (pip does, for the one it runs in).
# TOPTRAJ_PYTHON is on by default when all three are found.
if(NOT DEFINED TOPTRAJ_PYTHON OR TOPTRAJ_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the toptraj module is built for")
  endif()
  find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module NumPy OPTIONAL_COMPONENTS Development.Embed)
  if(Python3_FOUND)
    find_package(pybind11 2.6 QUIET CONFIG)
  endif()
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(toptraj_python_default ON)
else()
  set(toptraj_python_default OFF)
endif()
option(TOPTRAJ_PYTHON "Build the Python package (pybind11)" ${toptraj_python_default})
if(TOPTRAJ_PYTHON)
  toptraj_require(Python3_FOUND "python3-dev python3-numpy" "Python 3 with its headers and NumPy")
  toptraj_require(pybind11_FOUND pybind11-dev "pybind11")
  message(STATUS "toptraj: Python package for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
                 "NumPy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")
endif()
