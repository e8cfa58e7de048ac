#!/bin/sh
# The documented long fuzz run (docs/reliability.md): each target in turn (one fuzzer
# process at a time, niced: the machine is shared), RUNS executions from the committed
# corpus, new inputs kept in build/fuzz/longrun/<target>/corpus (not in the repository),
# logs in build/fuzz/longrun/<target>.log. A crash stops that target and leaves
# crash-* in build/fuzz/longrun/<target>/; the script's status is then 1.
# Usage: tests/fuzz/long_run.sh [RUNS] [TARGETS...]   (default 10000000; codec node scenario)
# MAX_TIME=s in the environment also bounds each target's run to s seconds (whichever
# of RUNS and MAX_TIME comes first; the log's stat::number_of_executed_units says which).
# Needs the fuzz preset built: cmake --preset fuzz && cmake --build --preset fuzz
set -u
cd "$(dirname "$0")/../.."
runs=${1:-10000000}
[ $# -gt 0 ] && shift
targets=${*:-codec node scenario}
out=build/fuzz/longrun
status=0
for t in $targets; do
  mkdir -p "$out/$t/corpus"
  extra=""
  [ -n "${MAX_TIME:-}" ] && extra="-max_total_time=$MAX_TIME"
  case $t in
    node) extra="$extra -max_len=1024" ;;            # up to ~1000 periods per input
    scenario) extra="$extra -max_len=8192 -dict=tests/fuzz/scenario.dict" ;;
    codec) extra="$extra -max_len=4096" ;;
  esac
  echo "=== fuzz_$t: $runs runs ($(date -u +%FT%TZ))"
  start=$(date +%s)
  # shellcheck disable=SC2086
  (cd "$out/$t" && nice -n 10 "$OLDPWD/build/fuzz/tests/fuzz/fuzz_$t" -runs="$runs" -seed=1 -timeout=10 \
     -rss_limit_mb=1024 -print_final_stats=1 $(echo $extra | sed "s|-dict=|-dict=$OLDPWD/|") \
     corpus "$OLDPWD/tests/fuzz/corpus/$t") > "$out/$t.log" 2>&1
  rc=$?
  end=$(date +%s)
  grep -E "^Done|stat::number_of_executed_units|stat::peak_rss_mb" "$out/$t.log"
  echo "fuzz_$t: exit $rc, $((end - start)) s, $(ls "$out/$t" | grep -c '^crash-\|^leak-\|^timeout-' || true) crash/leak/timeout files"
  [ $rc -eq 0 ] || status=1
done
exit $status
