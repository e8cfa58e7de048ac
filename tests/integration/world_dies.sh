#!/bin/sh
# A --world-cmd wrapper for formation-demo: runs the world (which is expected to crash,
# e.g. with --die-at-tick), then keeps "the world" alive for HOLD_S seconds so that the
# launcher does not stop the vehicles at once: they run on without their SYNC master.
#   world_dies.sh HOLD_S FORMATION_WORLD ARGS...
hold=$1
shift
"$@"
rc=$?
sleep "$hold"
exit $rc
