#!/bin/sh
# End-to-end: formation-demo -> (uml-run) -> formation-world + one formation-fake-vehicle
# per vehicle over vcan. Checks exit statuses and outputs of a converging run and of a
# run in which a kill fault ends vehicle 2 at t = 2.5 TU (expected: the stand-ins keep
# their slots, so the formation re-formed behind V1 is converged, status 0; the death
# recorded in summary.json, V3 judged against V1 at twice the gap, no "died
# unexpectedly"), and a realtime run.
#   demo_fake_vehicles.sh FORMATION_DEMO SOURCE_DIR WORK_DIR
set -u
demo=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail=0
check() { if eval "$1"; then echo "ok: $2"; else echo "FAIL: $2"; fail=1; fi; }
fake='{bin}/formation-fake-vehicle {scenario} --id {id}'

"$demo" "$src/host_sim/scenarios/default.toml" --out "$work/default" --no-plots --vehicle-cmd "$fake" \
  >"$work/default.out" 2>&1
rc=$?
cat "$work/default.out"
check "[ $rc -eq 0 ]" "default scenario with reference-tracking stand-ins converges (status $rc)"
for f in trace.csv summary.json bus.log logs/world.log; do
  check "[ -s '$work/default/$f' ]" "default: $f written"
done
check "[ -e '$work/default/logs/vehicle-5.log' ]" "default: a log per vehicle"
check "grep -q '\"converged\": true' '$work/default/summary.json'" "default: summary says converged"
# 501 periods x 5 vehicles + header
check "[ \$(wc -l < '$work/default/trace.csv') -eq 2506 ]" "default: one trace row per vehicle per period"
check "grep -q '\"actuator_rx\": 501' '$work/default/summary.json'" "default: every actuator frame counted"
check "grep -q ' vcan0 040#' '$work/default/bus.log'" "default: SYNC frames in bus.log"

"$demo" "$src/host_sim/scenarios/fault-kill-v2.toml" --out "$work/kill" --no-plots --vehicle-cmd "$fake" \
  >"$work/kill.out" 2>&1
rc=$?
cat "$work/kill.out"
check "[ $rc -eq 0 ]" "kill fault: the re-formed formation converged, status 0 (got $rc)"
check "grep -q '\"judged_lead\": 1, \"judged_separation\": 0.282842712, \"reformed_at\": 2.5' '$work/kill/summary.json'" \
  "kill fault: V3 judged against V1 at twice the gap from 2.5 TU"
check "! grep -q 'died unexpectedly' '$work/kill.out'" "kill fault: the scheduled death is not a failure"
check "grep -q '\"died_at\": 2.5' '$work/kill/summary.json'" "kill fault: death at 2.5 TU in summary.json"
# Realtime: wall-clock paced, so the result depends on the machine; only check that it
# runs to the end and traces every period.
"$demo" "$src/host_sim/scenarios/paper-case4-realtime.toml" --out "$work/rt" --no-plots --vehicle-cmd "$fake" \
  >"$work/rt.out" 2>&1
rc=$?
cat "$work/rt.out"
check "[ $rc -eq 0 ] || [ $rc -eq 1 ]" "realtime: runs to the end (status $rc)"
check "[ \$(wc -l < '$work/rt/trace.csv') -eq 2506 ]" "realtime: one trace row per vehicle per period"
exit $fail
