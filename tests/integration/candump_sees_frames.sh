#!/bin/sh
# Runs where vcan0 is up (inside uml-run): candump must see exactly the frames that
# hal::SocketCanPort sent. Usage: candump_sees_frames.sh PATH/TO/can_send_burst
set -eu
burst=$1
n=${N:-200}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
timeout 60 candump -L -n "$n" vcan0 > "$tmp/dump" &  # bounded: a lost frame fails, never hangs
dump_pid=$!
# Wait (bounded) until candump's socket is registered on vcan0, so no frame is missed.
i=0
until grep -q 'vcan0.*raw' /proc/net/can/rcvlist_all 2>/dev/null; do
  i=$((i + 1))
  if [ "$i" -gt 200 ]; then echo "candump did not start" >&2; exit 1; fi
  sleep 0.05
done
"$burst" vcan0 "$n" > "$tmp/sent"
wait "$dump_pid"
# candump -L: "(timestamp) vcan0 ID#DATA": drop the timestamp.
cut -d' ' -f2- "$tmp/dump" > "$tmp/seen"
if ! cmp -s "$tmp/sent" "$tmp/seen"; then
  echo "candump saw something else than what was sent:" >&2
  diff "$tmp/sent" "$tmp/seen" | head -20 >&2
  exit 1
fi
echo "candump saw all $n frames, identical"
