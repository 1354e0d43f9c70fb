cmake_minimum_required(VERSION 3.22)
project(toptraj VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TOPTRAJ_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TOPTRAJ_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TOPTRAJ_BUILD_CLI "Build the toptraj command" ON)
option(TOPTRAJ_FUZZ "Build the libFuzzer targets of fuzz/ with ASan + UBSan (needs clang, libclang-rt-14-dev)" OFF)
set(TOPTRAJ_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. 'address,undefined' or 'thread' (scripts/sanitize.sh)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ToptrajDependencies)

add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitized builds (scripts/sanitize.sh, scripts/fuzz.sh): every target, so that the libraries are checked too.
if(TOPTRAJ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TOPTRAJ_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(TOPTRAJ_SANITIZE "address,undefined")
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(TOPTRAJ_SANITIZE)
  add_compile_options(-fsanitize=${TOPTRAJ_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TOPTRAJ_SANITIZE})
endif()

# One static library per step of the data flow (docs/developing.md); each links only the steps below it.
# src/ is a private include root: "model/number_format.hpp", "nlp/blend_nlp.hpp", ...
function(toptraj_layer_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  string(REPLACE "toptraj_" "" export_name ${name})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name})
endfunction()

# model: polynomial, trajectory, exact check, problem and its validation.
toptraj_layer_library(toptraj_model model)
add_library(toptraj::model ALIAS toptraj_model)
target_link_libraries(toptraj_model PUBLIC Eigen3::Eigen)

# laws: the lecture's closed-form timing laws. Linking toptraj::laws needs no solver header.
toptraj_layer_library(toptraj_laws laws)
add_library(toptraj::laws ALIAS toptraj_laws)
target_link_libraries(toptraj_laws PUBLIC toptraj_model PRIVATE toptraj_suitesparse)

# nlp: solver-independent NLP formulations and the adapter interface (src/nlp/sparse_nlp.hpp).
toptraj_layer_library(toptraj_nlp nlp)
add_library(toptraj::nlp ALIAS toptraj_nlp)
target_link_libraries(toptraj_nlp PUBLIC toptraj_laws)

# nlp/ipopt, nlp/nlopt: the solver adapters, the only code that sees a solver header.
toptraj_layer_library(toptraj_ipopt nlp/ipopt)
add_library(toptraj::ipopt ALIAS toptraj_ipopt)
target_link_libraries(toptraj_ipopt PUBLIC toptraj_nlp PRIVATE PkgConfig::IPOPT toptraj_suitesparse)
# src/nlp/ipopt/blas_idamax.hpp: BLAS's idamax_ for the whole program. Nothing refers to its object by name, so
# every program that links this library is told to take it from the archive.
target_link_options(toptraj_ipopt INTERFACE "LINKER:--undefined=idamax_")
toptraj_layer_library(toptraj_nlopt nlp/nlopt)
add_library(toptraj::nlopt ALIAS toptraj_nlopt)
target_link_libraries(toptraj_nlopt PUBLIC toptraj_nlp PRIVATE NLopt::nlopt)

# methods: the registry, solve() and one file per method.
toptraj_layer_library(toptraj_methods methods)
add_library(toptraj::methods ALIAS toptraj_methods)
target_link_libraries(toptraj_methods PUBLIC toptraj_nlp PRIVATE toptraj_ipopt toptraj_nlopt)

# io: problem files, result JSON, the problem generator.
toptraj_layer_library(toptraj_io io)
add_library(toptraj::io ALIAS toptraj_io)
target_link_libraries(toptraj_io PUBLIC toptraj_methods PRIVATE nlohmann_json::nlohmann_json)

# report: everything of `toptraj report`.
toptraj_layer_library(toptraj_report report)
add_library(toptraj::report ALIAS toptraj_report)
target_link_libraries(toptraj_report PUBLIC toptraj_io PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

# toptraj: the whole library, what most users link.
add_library(toptraj INTERFACE)
add_library(toptraj::toptraj ALIAS toptraj)
target_link_libraries(toptraj INTERFACE toptraj_report)

if(TOPTRAJ_BUILD_CLI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp)
  file(GLOB TOPTRAJ_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
  add_executable(toptraj_cli ${TOPTRAJ_CLI_SOURCES})
  set_target_properties(toptraj_cli PROPERTIES OUTPUT_NAME toptraj)
  target_include_directories(toptraj_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(toptraj_cli PRIVATE toptraj CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
endif()

if(TOPTRAJ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TOPTRAJ_PYTHON)
  add_subdirectory(python)  # the `toptraj` Python package (python/README.md)
endif()
add_subdirectory(fuzz)
if(TOPTRAJ_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(DIRECTORY include/toptraj DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS toptraj toptraj_model toptraj_laws toptraj_nlp toptraj_ipopt toptraj_nlopt toptraj_methods toptraj_io
        toptraj_report toptraj_suitesparse EXPORT toptrajTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(TARGET toptraj_cli)
  install(TARGETS toptraj_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT toptrajTargets NAMESPACE toptraj:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toptraj)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/toptrajConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/toptrajConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toptraj)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/toptrajConfig.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/toptraj)
