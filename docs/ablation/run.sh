#!/usr/bin/env bash
# The bold-attacker ablation of docs/bold-attacker.md: `hola bold` runs (100 scenarios each:
# first 10 robots x first 10 obstacles in file order) on a sample of benchmark instances,
# under the reference policy, under it with one switch off at a time, and under hola's own
# policy. Writes one JSON document per run into OUT (default /tmp/bold-ablation); then
# `python3 docs/ablation/table.py OUT` prints the table. Deterministic (no seed involved).
# SENSOR (default von-neumann) and INSTANCES (default the three below) can be set in the
# environment; use one OUT per sensor.
#
#   [SENSOR=moore] [INSTANCES="..."] docs/ablation/run.sh [BENCHMARK] [OUT] [JOBS]
set -euo pipefail
BENCH=${1:-../shared/benchmark}
OUT=${2:-/tmp/bold-ablation}
JOBS=${3:-2}
HOLA=${HOLA:-target/release/hola}
INSTANCES=${INSTANCES:-"agents10_ex17 agents50_ex25 agents100_ex0"}
SENSOR=${SENSOR:-von-neumann}
# setting = schedule:detection
SETTINGS="(1,1):co-observation (1,1):localization (1,30):co-observation (1,30):localization (1,41):co-observation robust:co-observation"
SWITCHES="edge-wrap removal-bug first-neighbour enter-observed-forbidden dodge-switched-off collision-checks round-trip-shortcut robust-rule"
mkdir -p "$OUT"
jobs() {
  for i in $INSTANCES; do
    for st in $SETTINGS; do
      sched=${st%%:*}; det=${st##*:}
      key="${i}_${sched}_${det}"
      echo "hola|$key|$i|$sched|$det|--policy hola"
      echo "reference|$key|$i|$sched|$det|--policy reference"
      for sw in $SWITCHES; do
        # a switch that cannot change the run is not run: dodging only matters without
        # co-observation, the robust rule only for the robust schedule
        [[ $sw == dodge-switched-off && $det != localization ]] && continue
        [[ $sw == robust-rule && $sched != robust ]] && continue
        echo "off-$sw|$key|$i|$sched|$det|--policy reference --off $sw"
      done
    done
  done
}
one() {
  IFS='|' read -r cfg key inst sched det extra <<<"$1"
  mkdir -p "$OUT/$cfg"
  f="$OUT/$cfg/$key.json"
  [[ -s $f ]] && return 0
  # shellcheck disable=SC2086
  "$HOLA" bold "$BENCH" --instance "$inst" --schedule "$sched" --detection "$det" --sensor "$SENSOR" --json $extra >"$f.tmp"
  mv "$f.tmp" "$f"
}
export -f one
export OUT BENCH HOLA SENSOR
jobs | xargs -P "$JOBS" -I{} bash -c 'one "$@"' _ {}
