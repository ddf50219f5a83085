#!/bin/bash
# Sets up whatever is missing (scripts/setup.sh), builds and runs every test: gtest unit tests of
# the cores and the rostest integration tests. Last line: "N passed, N failed"; exit 1 on failure.
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn
bash "$ROOT/scripts/setup.sh" || { echo "0 passed, 1 failed"; exit 1; }
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"  # PATH, the workspace, loopback only
cd "$ROOT/catkin_ws"
rm -rf build/test_results
CATKIN="catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 -j${UAV_DQN_JOBS:-$(nproc)}"
if ! $CATKIN tests >tests_build.log 2>&1; then
  tail -n 60 tests_build.log
  echo "0 passed, 1 failed"
  exit 1
fi
# Every test's run target (catkin's run_tests runs them all, one after the other). The learner's
# two parts are computation with no clock in it: side by side, a core each (test_learner_parts).
# The rest one at a time: the rostests time their pipelines and must not starve each other.
targets="$(make -C build help | sed -nE 's/^\.\.\. (run_tests_uav_dqn_[a-z]+_.+)$/\1/p')"
one_at_a_time="$(echo "$targets" | grep -v "_gtest_test_learner_")"
if [ -z "$one_at_a_time" ]; then echo "no test targets in build/ (make help)"; echo "0 passed, 1 failed"; exit 1; fi
# What is shown of the tests' output: each test's name and outcome, the figures they print, and a
# failure's message (up to 60 lines of it, up to the next test's line).
show() {
  awk '/^\[ *(RUN|OK|FAILED|PASSED|SKIPPED) |RESULT|rays,|\[Testcase/ { print; failing = 0; next }
       /Failure/ { print; failing = /: Failure$/ ? 60 : 0; next }
       failing > 0 { print; if (--failing == 0) print "    (the rest of this failure is in build/test_results)" }'
}
$CATKIN test_learner_parts -j"$(nproc)" 2>&1 | show
# shellcheck disable=SC2086  # the target list splits into words
$CATKIN $one_at_a_time -j1 2>&1 | show
summary="$(catkin_test_results build/test_results 2>&1)"
echo "$summary" | grep -vE "^Summary" | grep -E "FAIL|ERROR|failure|error" || true
line="$(echo "$summary" | grep -E "^Summary:")"
echo "$line"
tests=$(echo "$line" | sed -E 's/.* ([0-9]+) tests.*/\1/')
errors=$(echo "$line" | sed -E 's/.* ([0-9]+) errors.*/\1/')
failures=$(echo "$line" | sed -E 's/.* ([0-9]+) failures.*/\1/')
skipped=$(echo "$line" | sed -E 's/.* ([0-9]+) skipped.*/\1/')
if [ -z "$line" ] || [ "${tests:-0}" -eq 0 ]; then echo "0 passed, 1 failed"; exit 1; fi
failed=$((errors + failures))
[ "${skipped:-0}" -gt 0 ] && echo "$skipped test(s) skipped (neither passed nor failed): see build/test_results"
echo "$((tests - failed - skipped)) passed, $failed failed"
[ "$failed" -eq 0 ]
