#!/usr/bin/env bash
# The capture suites `track --model` is measured on (tests/bench/RESULTS.md,
# "Skeleton-based tracking"): 19 captures tuned on, 13 others, 2 of another
# lab and marker set (the OptiTrack Plug-in-Gait tennis serve), 2 of a
# sparse rig (4 cameras), 4 at half the rate (60 Hz: every other frame of
# the 120 Hz trials), 2 on VGA cameras (640 x 480) and 4 walks of two more
# labs and marker sets (OptiTrack's 36 markers, Vicon Plug-in-Gait) and 2
# over a shiny floor (the markers near it mirrored in it) and 3 with a
# calibration off from the rig that filmed them (each camera turned by up to
# 0.15 degrees and moved by up to 3 mm since), simulated from the labelled
# trials of ../shared/data with the project's simulator.
#
#   tests/bench/quality_suite.sh make [WORK]         models and captures (once)
#   tests/bench/quality_suite.sh run TAG [WORK] [-- TRACK_ARGS...]
#                                                   track the suites, score, table
#   tests/bench/quality_suite.sh compare TAG_A TAG_B [WORK]
#
# WORK defaults to build/quality_suite. `run` writes WORK/out/TAG/CAPTURE/ (the
# track output and its evaluation.json) and WORK/out/TAG/scores.tsv; extra
# arguments after `--` go to every `track` (e.g. `-- --gap-fill false`).
# SKELTRACK_BIN (default build/bin/skeltrack) and SKELTRACK_SHARED_DATA (default
# ../shared/data) say where the binary and the data are. Needs python3 for the
# table.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${SKELTRACK_BIN:-$root/build/bin/skeltrack}"
data="${SKELTRACK_SHARED_DATA:-$root/../shared/data}"
numediart="$data/mocaprecovery_numediart"
markerset="$root/resources/markersets/cmu41.toml"
plugin_gait="$root/resources/markersets/plugin_gait.toml"
tennis="$data/kineticstoolkit/data/kinematics_tennis_serve.c3d"
optitrack="$root/resources/markersets/optitrack36.toml"
mocap36="$data/btkdata/C3DSamples/others/mocap36.c3d"
pig_walk="$data/pycgm/SampleData/Test_Files/Movement_trial.c3d"

die() { echo "quality_suite: $*" >&2; exit 1; }
command -v python3 > /dev/null || die "python3 is needed for the scores (./packaging/dev.sh deps installs it)"

# name|suite|model|simulate arguments
captures() {
  local bd="--trial $numediart/HDM_bd_05-01_01_120.c3d"
  local cmu="--trial $numediart/135_02.c3d"
  local s85="--trial $numediart/85_02.c3d"
  local mm="--trial $numediart/HDM_mm_01-02_03_120.c3d --start 2600 --frames 1200"
  local hard="--cameras 7 --rig-seed 7 --seed 3 --noise 0.4 --dropout 0.03"
  hard+=" --random-ghosts 0.3 --max-view-angle 80 --body-radius-scale 1.2"
  local noisy="--cameras 7 --rig-seed 13 --seed 13 --noise 0.35 --dropout 0.02"
  noisy+=" --random-ghosts 0.2"
  local part="--start 3000 --frames 1200"
  local half="--start 3000 --frames 2400 --stride 2"
  local calerr="--calibration-error 0.15 --calibration-error-mm 3"
  cat <<EOF
bd_8|tuned|bd|$bd $part --cameras 8
bd_6|tuned|bd|$bd $part --cameras 6
bd_7hard|tuned|bd|$bd $part $hard
bd_6b|tuned|bd|$bd $part --cameras 6 --rig-seed 2 --seed 2
bd_6r5|tuned|bd|$bd $part --cameras 6 --rig-seed 5 --seed 5
bd_6r7|tuned|bd|$bd $part --cameras 6 --rig-seed 7 --seed 7
cmu_8|tuned|cmu|$cmu $part --cameras 8
cmu_6|tuned|cmu|$cmu $part --cameras 6
cmu_7hard|tuned|cmu|$cmu $part $hard
cmu_6b|tuned|cmu|$cmu $part --cameras 6 --rig-seed 2 --seed 2
cmu_8b|tuned|cmu|$cmu $part --cameras 8 --rig-seed 3 --seed 3
cmu_6r5|tuned|cmu|$cmu $part --cameras 6 --rig-seed 5 --seed 5
cmu_6r7|tuned|cmu|$cmu $part --cameras 6 --rig-seed 7 --seed 7
s85_8|tuned|s85|$s85 --cameras 8
s85_6|tuned|s85|$s85 --cameras 6
s85_6b|tuned|s85|$s85 --cameras 6 --rig-seed 2 --seed 2
s85_6r5|tuned|s85|$s85 --cameras 6 --rig-seed 5 --seed 5
s85_6r7|tuned|s85|$s85 --cameras 6 --rig-seed 7 --seed 7
pkarate_8|tuned|procedural|--subject default --motion karate --cameras 8
bd4200_8r11|other|bd|$bd --start 4200 --frames 1200 --cameras 8 --rig-seed 11 --seed 11
bd4200_6r12|other|bd|$bd --start 4200 --frames 1200 --cameras 6 --rig-seed 12 --seed 12
bd4200_7noisy|other|bd|$bd --start 4200 --frames 1200 $noisy
cmu4000_8r11|other|cmu|$cmu --start 4000 --frames 1200 --cameras 8 --rig-seed 11 --seed 11
cmu4000_6r12|other|cmu|$cmu --start 4000 --frames 1200 --cameras 6 --rig-seed 12 --seed 12
cmu2500_6r13|other|cmu|$cmu --start 2500 --frames 1200 --cameras 6 --rig-seed 13 --seed 13
cmu4000_7noisy|other|cmu|$cmu --start 4000 --frames 1200 $noisy
s85_8r11|other|s85|$s85 --cameras 8 --rig-seed 11 --seed 11
s85_6r12|other|s85|$s85 --cameras 6 --rig-seed 12 --seed 12
mm_8|other|mm|$mm --cameras 8
mm_6|other|mm|$mm --cameras 6
mm_6r11|other|mm|$mm --cameras 6 --rig-seed 11 --seed 11 --noise 0.4
mm_7noisy|other|mm|$mm $noisy
tennis_8|lab|tennis|--trial $tennis --start 600 --frames 492 --cameras 8
tennis_6|lab|tennis|--trial $tennis --start 600 --frames 492 --cameras 6
bd_4|sparse|bd|$bd $part --cameras 4 --rig-seed 21 --seed 21
cmu_4|sparse|cmu|$cmu $part --cameras 4 --rig-seed 22 --seed 22
bd_8_60hz|rate|bd|$bd $half --cameras 8
bd_6_60hz|rate|bd|$bd $half --cameras 6
cmu_8_60hz|rate|cmu|$cmu $half --cameras 8
cmu_6_60hz|rate|cmu|$cmu $half --cameras 6
s85_7vga|vga|s85|$s85 --cameras 7 --rig-seed 4 --seed 4 --image-width 640 --image-height 480
cmu_6vga|vga|cmu|$cmu $part --cameras 6 --rig-seed 2 --seed 2 --image-width 640 --image-height 480
m36_8|gait|m36|--trial $mocap36 --cameras 8
m36_6|gait|m36|--trial $mocap36 --cameras 6 --rig-seed 2 --seed 2
pig_8|gait|pig|--trial $pig_walk --cameras 8
pig_6|gait|pig|--trial $pig_walk --cameras 6 --rig-seed 2 --seed 2
mm_8floor|floor|mm|$mm --cameras 8 --floor-reflections 0.7
cmu_8floor|floor|cmu|$cmu $part --cameras 8 --floor-reflections 0.7
cmu_6cal|calib|cmu|$cmu $part --cameras 6 $calerr
bd_8cal|calib|bd|$bd $part --cameras 8 $calerr
s85_6cal|calib|s85|$s85 --cameras 6 $calerr
EOF
}

cmd_make() {
  local work="$1"
  [ -x "$bin" ] || die "no binary at $bin (build first)"
  [ -d "$numediart" ] || die "no shared data at $numediart"
  [ -f "$tennis" ] || die "no tennis serve at $tennis"
  [ -f "$mocap36" ] && [ -f "$pig_walk" ] || die "no walks at $mocap36, $pig_walk"
  mkdir -p "$work/models" "$work/captures"
  local first="--start 0 --frames 2400 --markerset $markerset"
  declare -A model_args=(
    [bd]="--markers $numediart/HDM_bd_05-01_01_120.c3d $first"
    [cmu]="--markers $numediart/135_02.c3d $first"
    [s85]="--markers $numediart/85_12.c3d $first"
    [mm]="--markers $numediart/HDM_mm_01-02_03_120.c3d $first"
  )
  model_args[tennis]="--markers $tennis --start 0 --frames 600 --motion-stride 2"
  model_args[tennis]+=" --markerset $plugin_gait"
  # The two walks: calibrated on the whole trial tracked.
  model_args[m36]="--markers $mocap36 --markerset $optitrack"
  model_args[pig]="--markers $pig_walk --markerset $plugin_gait"
  for m in "${!model_args[@]}"; do
    [ -f "$work/models/$m.json" ] && continue
    echo "quality_suite: model $m"
    # shellcheck disable=SC2086
    "$bin" calibrate ${model_args[$m]} -o "$work/models/$m.json" > "$work/models/$m.log" 2>&1 \
      || die "calibrate failed for model $m (see $work/models/$m.log)"
  done
  if [ ! -f "$work/models/procedural.json" ]; then
    echo "quality_suite: model procedural"
    "$bin" simulate --subject default --motion calibration \
      -o "$work/models/procedural_calibration" > /dev/null
    # Its calibration motion filmed and tracked without a skeleton, as in the studio.
    local sim="$work/models/procedural_calibration"
    "$bin" calibrate "$sim" --seed "$sim/seed.csv" --markerset "$sim/markerset.toml" \
      -o "$work/models/procedural.json" > "$work/models/procedural.log" 2>&1
  fi
  captures | while IFS='|' read -r name _ model args; do
    [ -f "$work/captures/$name/seed.csv" ] && continue
    echo "quality_suite: capture $name"
    local set="$markerset"
    case "$model" in
      tennis | pig) set="$plugin_gait" ;;
      m36) set="$optitrack" ;;
    esac
    # shellcheck disable=SC2086
    "$bin" simulate $args --markerset "$set" -o "$work/captures/$name" > /dev/null
  done
}

cmd_run() {
  local tag="$1" work="$2"; shift 2
  [ -d "$work/captures" ] || die "no captures in $work: run '$0 make' first"
  local out="$work/out/$tag"
  mkdir -p "$out"
  printf 'capture\tsuite\taccuracy\tswaps\tghosts\tmissing\n' > "$out/scores.tsv"
  captures | while IFS='|' read -r name suite model _; do
    local dir="$out/$name"
    "$bin" track "$work/captures/$name" --model "$work/models/$model.json" \
      --seed "$work/captures/$name/seed.csv" -o "$dir" "$@" > "$dir.log" 2>&1 \
      || die "track failed on $name (see $dir.log)"
    "$bin" evaluate "$work/captures/$name" "$dir" > "$dir.evaluate.log" 2>&1 \
      || die "evaluate failed on $name (see $dir.evaluate.log)"
    python3 - "$dir/evaluation.json" "$name" "$suite" >> "$out/scores.tsv" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
o = e["overall"]
print(f"{sys.argv[2]}\t{sys.argv[3]}\t{e['accuracy']:.6f}\t{o['swap']}\t{o['ghost']}\t{o['missing']}")
PY
  done
  summary "$out/scores.tsv"
}

summary() {
  python3 - "$@" <<'PY'
import csv, sys
runs = [list(csv.DictReader(open(p), delimiter="\t")) for p in sys.argv[1:]]
names = [r["capture"] for r in runs[0]]
index = [{r["capture"]: r for r in rows} for rows in runs]
def cell(r):
    return f"{100 * float(r['accuracy']):.2f} % / {r['swaps']} / {r['ghosts']}"
for name in names:
    print(f"{name:16s} " + " | ".join(f"{cell(i[name]):22s}" if name in i else "-" for i in index))
for suite in ("tuned", "other", "lab", "sparse", "rate", "vga", "gait", "floor", "calib"):
    line = []
    for i in index:
        rows = [r for r in i.values() if r["suite"] == suite]
        if not rows:
            line.append("-")
            continue
        mean = 100 * sum(float(r["accuracy"]) for r in rows) / max(len(rows), 1)
        line.append(f"{mean:.3f} % / {sum(int(r['swaps']) for r in rows)} / "
                    f"{sum(int(r['ghosts']) for r in rows)} ({len(rows)})")
    print(f"{suite:16s} " + " | ".join(f"{s:22s}" for s in line))
PY
}

command="${1:-}"
case "$command" in
  make) cmd_make "${2:-$root/build/quality_suite}" ;;
  run)
    [ $# -ge 2 ] || die "usage: $0 run TAG [WORK] [-- TRACK_ARGS...]"
    tag="$2"; shift 2
    work="$root/build/quality_suite"
    if [ $# -gt 0 ] && [ "$1" != "--" ]; then work="$1"; shift; fi
    [ $# -gt 0 ] && [ "$1" = "--" ] && shift
    cmd_run "$tag" "$work" "$@"
    ;;
  compare)
    [ $# -ge 3 ] || die "usage: $0 compare TAG_A TAG_B [WORK]"
    work="${4:-$root/build/quality_suite}"
    summary "$work/out/$2/scores.tsv" "$work/out/$3/scores.tsv"
    ;;
  *) die "usage: $0 make|run|compare ..." ;;
esac
