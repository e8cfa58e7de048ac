#!/bin/sh
# package.example_host_vcan (inside uml-run, where vcan0 is up): the host example built
# against the installed package runs 100 control periods on vcan0; candump must see
# every frame its node reports as sent (node counters tx_frames), and that is at least
# one STATE_DEV per period plus the boot-up STATUS.
# Usage: example_host_vcan.sh PATH/TO/formation-example-host
set -eu
example=$1
periods=100
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
timeout 60 candump -L vcan0 > "$tmp/dump" &
dump_pid=$!
i=0
until grep -q 'vcan0.*raw' /proc/net/can/rcvlist_all 2>/dev/null; do
  i=$((i + 1))
  if [ "$i" -gt 200 ]; then echo "candump did not start" >&2; exit 1; fi
  sleep 0.05
done
"$example" vcan0 --periods "$periods" > "$tmp/out"
cat "$tmp/out"
sleep 0.2
kill "$dump_pid" 2>/dev/null || true
wait "$dump_pid" 2>/dev/null || true
sent=$(sed -n 's/.* tx_frames \([0-9]*\) .*/\1/p' "$tmp/out")
seen=$(wc -l < "$tmp/dump")
echo "node sent $sent frames, candump saw $seen"
if [ -z "$sent" ] || [ "$sent" -lt $((periods + 1)) ]; then
  echo "the node sent fewer than $((periods + 1)) frames" >&2; exit 1
fi
if [ "$seen" -ne "$sent" ]; then
  echo "candump saw $seen frames, the node sent $sent" >&2; exit 1
fi
