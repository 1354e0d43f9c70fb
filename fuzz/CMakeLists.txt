# The fuzz targets (docs/reliability.md): the problem-file loader and solve() on problems made of raw doubles.
# Every build replays the seed corpus and the kept inputs (fuzz/regressions/: edge cases and every fixed
# finding) through both targets, in the default suite. With TOPTRAJ_FUZZ=ON (clang) they are libFuzzer
# programs as well: scripts/fuzz.sh builds and runs them, and `ctest -L long` runs it for 60 s per target.

add_library(toptraj_fuzz_support STATIC fuzz_problem_bytes.cpp)
target_include_directories(toptraj_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(toptraj_fuzz_support PUBLIC toptraj)

add_executable(make_solve_seeds make_solve_seeds.cpp)
target_link_libraries(make_solve_seeds PRIVATE toptraj_fuzz_support)

foreach(target problem_file solve)
  add_executable(${target}_replay ${target}_fuzz.cpp replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE toptraj_fuzz_support)
  if(TOPTRAJ_FUZZ)
    add_executable(${target}_fuzz ${target}_fuzz.cpp)
    target_link_libraries(${target}_fuzz PRIVATE toptraj_fuzz_support)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

if(TOPTRAJ_BUILD_TESTS)
  set(seeds ${CMAKE_CURRENT_BINARY_DIR}/solve_seeds)
  add_test(NAME fuzz_corpus.solve_seeds COMMAND make_solve_seeds ${seeds} ${PROJECT_SOURCE_DIR}/problems)
  set_tests_properties(fuzz_corpus.solve_seeds PROPERTIES LABELS unit FIXTURES_SETUP solve_seeds)
  # Under a sanitizer (scripts/sanitize.sh, which .ci/run runs) one seed in 4; every kept regression still runs.
  set(seed_stride 1)
  if(TOPTRAJ_SANITIZE)
    set(seed_stride 4)
  endif()
  add_test(NAME fuzz_corpus.solve
           COMMAND solve_replay --every ${seed_stride} ${seeds} --every 1 ${CMAKE_CURRENT_SOURCE_DIR}/regressions/solve)
  set_tests_properties(fuzz_corpus.solve PROPERTIES LABELS unit FIXTURES_REQUIRED solve_seeds)
  add_test(NAME fuzz_corpus.problem_file
           COMMAND problem_file_replay ${PROJECT_SOURCE_DIR}/problems ${CMAKE_CURRENT_SOURCE_DIR}/regressions/problem_file)
  set_tests_properties(fuzz_corpus.problem_file PROPERTIES LABELS unit)
  # A short libFuzzer run of each target in a clang build of its own (build-fuzz/ beside the sources).
  add_test(NAME fuzz.short_run COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 60)
  set_tests_properties(fuzz.short_run PROPERTIES LABELS long TIMEOUT 3600 RUN_SERIAL TRUE)
endif()
