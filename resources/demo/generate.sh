#!/usr/bin/env bash
# The bundled demo's recipe: two captures of the procedural subject, filmed by
# 8 simulated cameras with the default corruption (0.25 px noise, dropout,
# random and static ghosts, merges, splits, body occlusion). The build runs
# this with its own skeltrack (CMake target `demo`, part of ALL), so the demo
# needs nothing outside the project. Fixed seeds: every build makes the same
# captures.
#
#   resources/demo/generate.sh SKELTRACK_BINARY OUTPUT_DIR
#
# OUTPUT_DIR/calibration: the calibration motion (each joint in turn, 35 s
#   at 100 Hz), for `skeltrack calibrate`.
# OUTPUT_DIR/karate: kicks, punches, a turn and steps (11.5 s at 100 Hz).
# Each holds capture.toml, calibration.toml, centroids.csv, seed.csv,
# markerset.toml and truth/ (markers.csv, centroids.csv, subject.json, joints.csv).
# Then, as the studio's Calibrate and Track-with-model runs do it:
# OUTPUT_DIR/calibration/out: the calibration motion tracked without skeleton;
# OUTPUT_DIR/calibration/MODEL.json (+ report/ with skeleton.bvh): calibrated
#   from those trajectories;
# OUTPUT_DIR/karate/out: karate tracked with that model (markers.csv,
#   labelled.c3d, report.json with the DOF curves, skeleton.bvh), which
#   `skeltrack-studio --demo` opens with the fitted skeleton.
set -euo pipefail
skeltrack="$1"
out="$2"
mkdir -p "$out"
"$skeltrack" simulate --subject default --motion calibration --cameras 8 \
  --seed 2001 --rig-seed 7 --subject-seed 3 -o "$out/calibration" >/dev/null
"$skeltrack" simulate --subject default --motion karate --cameras 8 \
  --seed 2002 --rig-seed 7 --subject-seed 3 \
  --calibration "$out/calibration/calibration.toml" -o "$out/karate" >/dev/null
"$skeltrack" track "$out/calibration" --no-skeleton --markerset \
  "$out/calibration/markerset.toml" --seed "$out/calibration/seed.csv" \
  -o "$out/calibration/out" --progress 0 >/dev/null
"$skeltrack" calibrate --markers "$out/calibration/out/markers.csv" \
  --markerset "$out/calibration/markerset.toml" -o "$out/calibration/MODEL.json" \
  --report "$out/calibration/report" --motion-stride 4 >/dev/null 2>&1
"$skeltrack" track "$out/karate" --model "$out/calibration/MODEL.json" \
  --markerset "$out/karate/markerset.toml" --seed "$out/karate/seed.csv" \
  -o "$out/karate/out" --progress 0 >/dev/null 2>&1
echo "demo captures written to $out/calibration and $out/karate (tracked with the model)"
