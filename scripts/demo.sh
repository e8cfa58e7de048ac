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
# Only what the demo runs (the test suite builds the rest).
cmake --build --preset host --target formation-demo formation-world formation-vehicle
exec build/host/host_sim/apps/formation-demo "$@"
