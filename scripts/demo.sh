#!/usr/bin/env bash
# The main job: builds the firmware and the simulator and flies the paper's
# five-vehicle formation (default scenario). Extra arguments go to the launcher.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
formation_install_deps

if [ ! -f build/host/build.ninja ]; then
  cmake --preset host >/dev/null
fi
# An aircraft scenario (plant = "aerosonde"...) is the paper's UAV case: today it flies in
# one process (formation-uav: the firmware formation law and autopilot per aircraft, the
# 6-DOF plant), not yet as firmware processes over vcan (docs/uav.md); its figures follow.
if [ $# -ge 1 ] && [ -f "$1" ] && grep -Eq '^[[:space:]]*plant[[:space:]]*=[[:space:]]*"aerosonde' "$1"; then
  scen=$1; shift
  out="out/$(basename "$scen" .toml)"
  if [ "${1:-}" = "--out" ] && [ $# -ge 2 ]; then out=$2; shift 2; fi
  cmake --build --preset host --target formation-uav
  build/host/host_sim/apps/formation-uav --scenario "$scen" --out "$out" "$@"
  exec "$FORMATION_PYTHON" host_sim/tools/plot_uav.py "$out"
fi
# Only what the demo runs (the test suite builds the rest).
cmake --build --preset host --target formation-demo formation-world formation-vehicle
exec build/host/host_sim/apps/formation-demo "$@"
