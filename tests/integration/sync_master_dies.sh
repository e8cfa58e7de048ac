#!/bin/sh
# The SYNC master dies (docs/reliability.md, "Fault campaign"): the world process, which
# is also every vehicle's sensors, crashes right after sending period 100's frames
# (formation-world --die-at-tick 100); the launcher is kept waiting 3 s
# (world_dies.sh). Checked in the vehicles' logs:
#   realtime (paper-case4-realtime, 40 ms periods): every vehicle's timer runs on, its
#     sensor samples stop, and it enters mode 4 (fault: sensor timeout, zero command)
#     within sensor_timeout_ticks + 1 = 6 periods of the last sample, i.e. at tick
#     100 + 6 (allowed 100 + 5 .. 100 + 8: the tick number follows the timer);
#   lockstep (default): no vehicle runs a period after SYNC(100): without a SYNC there
#     is no new command (the last one stands) until the idle timeout.
#   sync_master_dies.sh FORMATION_DEMO SOURCE_DIR WORK_DIR
set -u
demo=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail=0
check() { if eval "$1"; then echo "ok: $2"; else echo "FAIL: $2"; fail=1; fi; }
wrap="$src/tests/integration/world_dies.sh 3 {bin}/formation-world {scenario} --out {out} --progress-fd 3 {realtime} --die-at-tick 100"

"$demo" "$src/host_sim/scenarios/paper-case4-realtime.toml" --out "$work/rt" --no-plots --world-cmd "$wrap" \
  >"$work/rt.out" 2>&1
echo "realtime: formation-demo status $?"
cat "$work/rt.out"
for v in 1 2 3 4 5; do
  log="$work/rt/logs/vehicle-$v.log"
  line=$(grep -m1 "mode 1 -> 4" "$log")
  tick=$(echo "$line" | sed -n 's/.* tick \([0-9]*\): mode 1 -> 4.*/\1/p')
  echo "V$v: ${line:-no fault mode}"
  check "[ -n '$tick' ] && [ '$tick' -ge 105 ] && [ '$tick' -le 108 ]" \
    "realtime: V$v in fault mode (zero command) at tick ${tick:-none}, i.e. $(( ${tick:-0} - 100 )) periods after the last SYNC"
  fl=$(echo "$line" | sed -n 's/.*faults 0x\([0-9a-f]*\).*/\1/p')
  check "[ \$(( 0x${fl:-0} & 1 )) -eq 1 ]" "realtime: V$v's fault flags 0x${fl:-none} include the sensor timeout (0x01)"
done

"$demo" "$src/host_sim/scenarios/default.toml" --out "$work/ls" --no-plots --world-cmd "$wrap" >"$work/ls.out" 2>&1
echo "lockstep: formation-demo status $?"
for v in 1 2 3 4 5; do
  log="$work/ls/logs/vehicle-$v.log"
  check "grep -q 'stopped (signal) after 101 periods, last tick 100' '$log'" \
    "lockstep: V$v ran periods 0..100 and none after the SYNC master died"
done
exit $fail
