#!/bin/sh
# A --vehicle-cmd wrapper for formation-demo that crashes one vehicle on purpose:
#   kill_one_vehicle.sh VICTIM_ID DELAY_S FORMATION_VEHICLE SCENARIO ID
# Vehicle VICTIM_ID runs for DELAY_S seconds, then the wrapper SIGKILLs it and dies by
# SIGKILL itself, as a crashed vehicle process would; every other id is exec'ed as is.
victim=$1 delay=$2 bin=$3 scen=$4 id=$5
[ "$id" = "$victim" ] || exec "$bin" "$scen" --id "$id"
"$bin" "$scen" --id "$id" &
child=$!
sleep "$delay"
kill -KILL "$child"
wait "$child"
kill -KILL $$
