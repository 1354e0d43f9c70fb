include(GoogleTest)
# One executable per *_test.cpp, so each area builds and runs on its own.
file(GLOB TOPTRAJ_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${TOPTRAJ_TEST_SOURCES})
  get_filename_component(test_name ${source} NAME_WE)
  add_executable(${test_name} ${source})
  target_include_directories(${test_name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${test_name} PRIVATE toptraj toptraj_ipopt toptraj_nlopt toptraj_suitesparse
                        nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${test_name} PRIVATE
    TOPTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TOPTRAJ_CLI_PATH="$<$<TARGET_EXISTS:toptraj_cli>:$<TARGET_FILE:toptraj_cli>>")
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  # The same program with about ten times the randomized cases: `ctest -L long` (left out of scripts/test.sh).
  add_test(NAME ${test_name}.long COMMAND ${test_name})
  set_tests_properties(${test_name}.long PROPERTIES LABELS long ENVIRONMENT TOPTRAJ_LONG_TESTS=1)
endforeach()

# Includes point only down the data flow (model -> laws -> nlp -> adapters -> methods -> io -> report -> cli).
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)

# The soak (docs/reliability.md): seeded random and adversarial problems through every method, each result
# checked three ways. `toptraj_soak` runs it at any size; soak_test runs a seeded subset in the default suite.
file(GLOB TOPTRAJ_SOAK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/soak/*.cpp)
list(FILTER TOPTRAJ_SOAK_SOURCES EXCLUDE REGEX "soak_main\\.cpp$")
add_library(toptraj_soak_support STATIC ${TOPTRAJ_SOAK_SOURCES})
target_include_directories(toptraj_soak_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(toptraj_soak_support PUBLIC toptraj toptraj_ipopt toptraj_nlopt nlohmann_json::nlohmann_json Threads::Threads)
add_executable(toptraj_soak ${CMAKE_CURRENT_SOURCE_DIR}/soak/soak_main.cpp)
target_link_libraries(toptraj_soak PRIVATE toptraj_soak_support)
target_link_libraries(soak_test PRIVATE toptraj_soak_support)
target_link_libraries(blend_opt_small_tolerance_test PRIVATE toptraj_soak_support)
target_link_libraries(nlp_second_opinion_test PRIVATE toptraj_soak_support)
target_link_libraries(fixed_time_blend_test PRIVATE toptraj_soak_support)
# The concurrency test again under ThreadSanitizer, in a build of its own (build-tsan/ beside the sources).
add_test(NAME concurrency_test.thread_sanitizer COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize.sh thread concurrency_test)
set_tests_properties(concurrency_test.thread_sanitizer PROPERTIES LABELS long TIMEOUT 3600 RUN_SERIAL TRUE)

# The mutation test of the guards: each mutation of scripts/mutants.sh against the default suite, in build-mutants/.
add_test(NAME mutants COMMAND ${PROJECT_SOURCE_DIR}/scripts/mutants.sh)
set_tests_properties(mutants PROPERTIES LABELS long TIMEOUT 10800 RUN_SERIAL TRUE)
