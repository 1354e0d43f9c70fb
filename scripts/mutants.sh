#!/usr/bin/env bash
# Mutation testing of the guards: applies each realistic one-line mutation below, one at a time, to a copy of
# the sources (the work tree is never touched), builds it in build-mutants/ and runs tests on it:
#   TOPTRAJ_MUTANTS_SCOPE=suite (default)  the whole default suite (ctest without the label `long`, stopping at
#                                           the first failing test)
#   TOPTRAJ_MUTANTS_SCOPE=relevant         only the test programs of the mutated area (the lists below)
# and reports whether the tests kill it. Every mutation must be killed, or be marked equivalent with the
# reason; the exit status is 1 otherwise. Results: build-mutants/mutants.md.
# Usage: scripts/mutants.sh [ID...]   (default: every mutation). ctest -L long runs it (test `mutants`);
# docs/reliability.md records the last run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${TOPTRAJ_MUTANTS_DIR:-$root/build-mutants}"
scope="${TOPTRAJ_MUTANTS_SCOPE:-suite}"
jobs="${TOPTRAJ_MUTANTS_JOBS:-$(nproc)}"  # parallel build and ctest jobs

# The test programs of each area, for the relevant scope.
model_tests="trajectory_check_test trajectory_check_oracle_test polynomial_test problem_test validation_edges_test trajectory_test method_properties_test"
law_tests="bang_coast_bang_test synchronization_test parabolic_blend_test blended_plan_test optimality_brute_force_test method_properties_test"
nlp_tests="blend_nlp_test blend_opt_test nlp_faults_test"

# id | file | exact text of the original line (must occur once) | its replacement | what the mutation does | area | equivalent: why (or empty)
mutations=(
  "check-last-waypoint|src/model/trajectory_check.cpp|  for (int i = 1; i + 1 < waypoints; ++i) {|  for (int i = 1; i + 2 < waypoints; ++i) {|exact check skips the last interior waypoint's deviation|model|"
  "check-joint-limit|src/model/trajectory_check.cpp|      const double velocity_ratio = velocity / problem.limits.velocity(j);|      const double velocity_ratio = velocity / problem.limits.velocity(0);|exact check divides every joint's speed by joint 0's limit|model|"
  "check-window-end|src/model/trajectory_check.cpp|    candidates.push_back(upper);|    // candidates.push_back(upper);|deviation search forgets the end of each piece's window|model|"
  "check-tolerance|src/model/trajectory_check.cpp|  if (!(max_deviation <= problem.tolerance + tolerances.deviation))|  if (!(max_deviation <= 2.0 * problem.tolerance + tolerances.deviation))|exact check allows twice the tolerance|model|"
  "check-deviation-prefilter|src/model/trajectory_check.cpp|  return 0.5 * (at_lower + at_upper + (upper - lower) * std::sqrt(squared_speed)) * (1.0 + 1e-12);|  return 0.05 * (at_lower + at_upper + (upper - lower) * std::sqrt(squared_speed)) * (1.0 + 1e-12);|path-deviation prefilter's bound from a part's ends at a tenth (parts that raise the maximum are skipped)|model|"
  "check-acceleration-jump|src/model/trajectory_check.cpp|        const double acceleration_jump = std::abs(evaluate_row(coefficients, j, 2, length) - 2.0 * next(j, 2));|        const double acceleration_jump = std::abs(evaluate_row(coefficients, j, 2, length) - next(j, 2));|acceleration jump compares with the coefficient instead of the second derivative|model|"
  "roots-bracket-side|src/model/polynomial.cpp|    if ((value < 0.0) == (value_lower < 0.0)) {|    if ((value < 0.0) != (value_lower < 0.0)) {|root finder keeps the wrong half of the bracket|model|"
  "roots-iterations|src/model/polynomial.cpp|  for (int iteration = 0; iteration < 200; ++iteration) {|  for (int iteration = 0; iteration < 3; ++iteration) {|root finder stops after 3 steps (imprecise extrema)|model|"
  "roots-quadratic-monotone|src/model/polynomial.cpp|  if (degree <= 1) return;  // monotone: the ends are the extrema|  if (degree <= 2) return;  // monotone: the ends are the extrema|extremum search takes quadratics for monotone (misses interior peaks)|model|"
  "roots-linear-sign|src/model/polynomial.cpp|    const double root = -coefficients[0] / coefficients[1];|    const double root = coefficients[0] / coefficients[1];|root of a linear polynomial with the wrong sign|model|"
  "blend-ramped-half-cut|src/laws/parabolic_blend.cpp|  if (full.deviation > problem.tolerance) sizing.max_squared_scale = problem.tolerance / full.deviation;|  if (full.deviation > problem.tolerance) sizing.max_squared_scale = 0.5 * problem.tolerance / full.deviation;|ramped blend law cuts corners at half the allowed size|law|"
  "blend-constant-half-cut|src/laws/parabolic_blend.cpp|      entry = exit = slower * std::sqrt(tolerance_ / equal_cut);|      entry = exit = slower * std::sqrt(0.5 * tolerance_ / equal_cut);|constant-speed blend law (method blend) cuts corners at half the allowed size|law|"
  "trapezoid-peak|src/laws/bang_coast_bang_minimum_time.cpp|    const double peak_squared = first_acceleration * input.displacement + 0.5 * (v0 * v0 + vT * vT);|    const double peak_squared = first_acceleration * input.displacement + 0.5 * (v0 * v0 - vT * vT);|bang-coast-bang peak velocity with a sign error (eq. 31)|law|"
  "sync-blocked-interval|src/laws/synchronization.cpp|      const double earliest = joint.earliest_feasible(duration);|      const double earliest = joint.minimum;|time synchronization ignores blocked intervals|law|"
  "nlp-jacobian-sign|src/nlp/blend_nlp.cpp|      emit(r, corner.exit, scale * 2.0 * (o - e * c) * b * b);|      emit(r, corner.exit, scale * 2.0 * (o + e * c) * b * b);|deviation row's Jacobian with a sign error|nlp|"
  "nlp-hessian-factor|src/nlp/blend_nlp.cpp|    emit(corner.duration, corner.duration, factor_deviation * 2.0 * change_squared);|    emit(corner.duration, corner.duration, factor_deviation * change_squared);|deviation row's Hessian without its factor 2|nlp|"
  "fallback-longer-ok|src/methods/nlp_method.cpp|  if (solved->duration > warm.duration * (1.0 + kDurationRoundingSlack))|  if (false && solved->duration > warm.duration * (1.0 + kDurationRoundingSlack))|NLP method reports \"ok\" for a converged point longer than its warm start|nlp|"
  "fallback-unconverged-longer|src/methods/nlp_method.cpp|    if (solved && solved->duration < warm.duration) warm = std::move(*solved);|    if (solved) warm = std::move(*solved);|NLP method returns an unconverged point even when it is longer than the warm start|nlp|"
  "fallback-distrust-ignored|src/methods/nlp_method.cpp|  if (!guarded.distrust.empty()) run.converged = false;|  // if (!guarded.distrust.empty()) run.converged = false;|NLP driver believes a run it caught misbehaving (NaN, infeasible, overrun)|nlp|"
  "validate-limit-above-1e9|src/model/problem.cpp|    else if (limits(j) < kSmallestLimit \|\| limits(j) > kLargestLimit)|    else if (limits(j) < kSmallestLimit)|validation accepts a limit above 1e9|model|"
  "validate-boundary-speed|src/model/problem.cpp|    if (std::abs(velocity(j)) > limits(j))|    if (std::abs(velocity(j)) >= limits(j))|validation rejects a boundary speed exactly at its limit|model|"
)

selected=("$@")
is_selected() {
  [ ${#selected[@]} -eq 0 ] && return 0
  local id
  for id in "${selected[@]}"; do [ "$id" = "$1" ] && return 0; done
  return 1
}

# A copy of the sources: tracked and untracked files of the work tree, ignored ones (build folders) left out.
source_copy="$work/source"
rm -rf "$source_copy"
mkdir -p "$source_copy"
(cd "$root" && git ls-files -z --cached --others --exclude-standard | xargs -0 -I{} sh -c '[ -f "{}" ] && echo "{}"' |
  tar -cf - -T -) | tar -xf - -C "$source_copy"

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# The build folder inside the copy, as build/ is inside a work tree: with CCACHE_BASEDIR set above both, ccache
# sees the same relative paths and compiles only what a mutation changed.
build="$source_copy/build"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(dirname "$root")}"
cmake -S "$source_copy" -B "$build" -DCMAKE_BUILD_TYPE=Release -DTOPTRAJ_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" --parallel "$jobs" >/dev/null

# Without a mutation the tests must pass, or every mutation would count as killed.
if [ "$scope" = relevant ]; then
  for program in $(printf '%s\n' $model_tests $law_tests $nlp_tests | sort -u); do
    if ! "$build/tests/$program" --gtest_brief=1 >"$work/baseline.$program.log" 2>&1; then
      echo "mutants.sh: $program fails without a mutation (see $work/baseline.$program.log)" >&2
      exit 2
    fi
  done
fi

report="$work/mutants.md"
printf 'Scope: %s\n\n| mutation | file | what it does | result | killed by |\n|---|---|---|---|---|\n' "$scope" >"$report"
survivors=0
for entry in "${mutations[@]}"; do
  IFS='|' read -r id file original replacement what area equivalent <<<"${entry//\\|/$'\x1f'}"
  original="${original//$'\x1f'/|}"
  replacement="${replacement//$'\x1f'/|}"
  is_selected "$id" || continue
  target="$source_copy/$file"
  count="$(grep -cF -- "$original" "$target" || true)"
  if [ "$count" != 1 ]; then
    echo "mutants.sh: $id: the original line occurs $count times in $file (update scripts/mutants.sh)" >&2
    exit 2
  fi
  cp "$target" "$target.original"
  ORIGINAL="$original" REPLACEMENT="$replacement" perl -0pi -e 's/\Q$ENV{ORIGINAL}\E/$ENV{REPLACEMENT}/' "$target"
  result="survived"
  killer=""
  programs=""
  case "$area" in model) programs="$model_tests" ;; law) programs="$law_tests" ;; nlp) programs="$nlp_tests" ;; esac
  if [ "$scope" = suite ]; then
    if ! cmake --build "$build" --parallel "$jobs" >"$work/$id.build.log" 2>&1; then
      result="killed"
      killer="does not compile"
    elif ! (cd "$build" && ctest --parallel "$jobs" --label-exclude long --stop-on-failure >"$work/$id.test.log" 2>&1); then
      result="killed"
      killer="$(grep -E '\*\*\*Failed|\*\*\*Exception|\*\*\*Timeout' "$work/$id.test.log" | head -3 |
                sed -E 's/^ *[0-9]+\/[0-9]+ Test +#[0-9]+: ([^ ]+).*/\1/' | paste -sd, -)"
    fi
  else
    # shellcheck disable=SC2086
    if ! cmake --build "$build" --parallel "$jobs" --target $programs >"$work/$id.build.log" 2>&1; then
      result="killed"
      killer="does not compile"
    else
      : >"$work/$id.test.log"
      for program in $programs; do
        if ! "$build/tests/$program" --gtest_brief=1 >>"$work/$id.test.log" 2>&1; then
          result="killed"
          killer="$killer${killer:+, }$program: $(grep -E '^\[  FAILED  \] [A-Za-z]' "$work/$id.test.log" | head -1 |
                                                  sed -E 's/^\[  FAILED  \] ([^ ]+).*/\1/')"
          break
        fi
      done
    fi
  fi
  mv "$target.original" "$target"
  # The copy kept the time of the backup, older than the mutant's objects: without this, make would keep the
  # mutation compiled in for every later mutation of another file.
  touch "$target"
  if [ "$result" = survived ] && [ -n "$equivalent" ]; then result="equivalent: $equivalent"; fi
  if [ "$result" = survived ]; then survivors=$((survivors + 1)); fi
  printf '| %s | %s | %s | %s | %s |\n' "$id" "$file" "$what" "$result" "$killer" >>"$report"
  echo "mutants.sh: $id: $result${killer:+ ($killer)}" >&2
done
# Leave the build matching the sources again.
cmake --build "$build" --parallel "$jobs" >/dev/null
cat "$report"
[ "$survivors" -eq 0 ]
