#!/usr/bin/env bash
# The thinning experiment (thesis 6.2; issues 5 and 19), regenerated from nothing but the build:
#
#  1. datasets: for each of the 9 (whorl, epoch) combinations, `bunch-generator dataset` writes
#     800 training and 200 test tuples FL,LS,WS,AS,FD -> L (perception on the rendered frame; L
#     axial, DESIGN 4.0). Seed 100 + 10 W + E per combination; the test rows are other bunches than
#     the training rows (bunch seeds 800..999 of the same stream). For 1st/1st also the same seed
#     with the first-fruitlet distance drawn per spikelet (`--first-fruitlet per-spikelet`, thesis
#     3.2.3's per-curve reading: the sensitivity run).
#  2. the complexity analysis of 1st whorl / 1st epoch (datethin-learn analyze: PCA, LLE, figures
#     11, 12, 13, 15 with gnuplot) on its training tuples FL,LS,WS,AS,FD,L.
#  3. per combination, on the 800 training tuples FL,LS,WS,AS,FD: a grid-searched MLP (the thesis
#     grid `thinning`, 32 configurations, for 1st/1st; `$GRID_OTHERS`, by default `thinning-small`
#     = layers 9, 21 x neurons 64, 128 x learning rates 0.001, 0.0005, for the other eight, to
#     bound the compute), Gaussian kernel ridge and Nadaraya-Watson (bandwidth and ridge by
#     leave-one-out). Every method holds out the same 20 % validation split (seed 1).
#     For 1st/1st also the thesis's four inputs FL,LS,WS,AS, each on both first-fruitlet readings.
#  4. every model and the trivial predictor (the training mean, the fixed-length predictor) on the
#     200 test tuples: MSAE of L.
#  5. the model shipped per combination is the five-input method with the lowest *validation*
#     MSAE (never the test set): copied to $MODELS/thinning_w{W}_e{E}.json + .weights.bin (the
#     meta-mapper service's model directory, docs/meta-mapper.md).
#     Then, for 1st/1st, kernel ridge on ground-truth inputs: what limits the error.
#  6. a fresh 1st/1st test set (200 bunches) from a seed drawn at run time (or $FRESH_SEED),
#     evaluated with the shipped 1st/1st model (`datethin-learn evaluate`).
#
# Prints table (a), the 1st/1st reproduction (4 vs 5 inputs x per-bunch vs per-spikelet first
# fruitlet), and table (b), all nine with 5 inputs (markdown), and writes them to $OUT/table.md;
# every file of the run is under $OUT.
# Compute: about 25 minutes of CPU on one thread (--threads 1), most of it the four 1st/1st grids.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: bench/learning/thinning_experiment.sh [--help]
Environment (defaults):
  BUILD=build               build folder with bin/bunch-generator and bin/datethin-learn
  OUT=$BUILD/thinning       where datasets, models, evaluations and the table go
  MODELS=models             where the winning models are copied (the service's model directory)
  THREADS=1                 threads for dataset generation and grid search
  GRID_FIRST=thinning       MLP grid for 1st whorl / 1st epoch (the thesis grid)
  GRID_OTHERS=thinning-small  MLP grid for the other eight combinations
  WIDTH=640 HEIGHT=480      rendered frame size for perception
  FRESH_SEED=               seed of the fresh 1st/1st test set (default: drawn from /dev/urandom)
  REUSE=0                   1: keep datasets, models and evaluations already in $OUT (resume a run)
  SHIP=1                    0: do not copy the winners to $MODELS
EOF
}
if [[ "${1:-}" == "--help" || "${1:-}" == "-h" ]]; then usage; exit 0; fi
if [[ $# -gt 0 ]]; then usage >&2; exit 2; fi

cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
OUT=${OUT:-$BUILD/thinning}
MODELS=${MODELS:-models}
THREADS=${THREADS:-1}
GRID_FIRST=${GRID_FIRST:-thinning}
GRID_OTHERS=${GRID_OTHERS:-thinning-small}
WIDTH=${WIDTH:-640}
HEIGHT=${HEIGHT:-480}
REUSE=${REUSE:-0}
SHIP=${SHIP:-1}
FRESH_SEED=${FRESH_SEED:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}
GEN=$BUILD/bin/bunch-generator
LEARN=$BUILD/bin/datethin-learn
PY=/usr/bin/python3
for b in "$GEN" "$LEARN"; do
  [[ -x "$b" ]] || { echo "thinning_experiment: $b missing; build it: cmake --build $BUILD --target bunch-generator datethin-learn" >&2; exit 1; }
done
command -v gnuplot >/dev/null || echo "thinning_experiment: gnuplot not on PATH: the analysis writes no PNGs (deploy/install-deps.sh)" >&2
mkdir -p "$OUT/data" "$OUT/models" "$OUT/eval"
START=$SECONDS
stage() { echo "== [$(( SECONDS - START )) s] $*" >&2; }

# 1. Datasets.
dataset() {  # dir whorl epoch first_fruitlet_reading
  local d=$1
  if [[ "$REUSE" == 1 && -s $d/train.csv && -s $d/test.csv ]]; then return; fi
  stage "dataset whorl $2 epoch $3 (seed $((100 + 10 * $2 + $3)), first fruitlet $4)"
  "$GEN" dataset --whorl "$2" --epoch "$3" --seed $((100 + 10 * $2 + $3)) --out "$d" --train 800 --test 200 \
    --width "$WIDTH" --height "$HEIGHT" --threads "$THREADS" --first-fruitlet "$4" 2>&1 | tail -1 >&2
}
for w in 1 2 3; do for e in 1 2 3; do dataset "$OUT/data/w${w}e${e}" "$w" "$e" per-bunch; done; done
dataset "$OUT/data/w1e1_per_spikelet" 1 1 per-spikelet

# 2. Complexity analysis of 1st/1st.
stage "analyze whorl 1 epoch 1"
"$LEARN" analyze --data "$OUT/data/w1e1/train.csv" --columns FL,LS,WS,AS,FD,L --out "$OUT/analysis_w1e1" >&2 || \
  echo "thinning_experiment: analyze failed (see above); continuing" >&2

# 3-4. Models and their test errors. A run is named CASE: data folder, inputs, whorl, epoch.
train_case() {  # name data_dir inputs whorl epoch grid
  local name=$1 data=$2 inputs=$3 w=$4 e=$5 grid=$6
  for method in mlp kernel-ridge kernel; do
    local m=$OUT/models/${name}_${method}.json
    if [[ "$REUSE" == 1 && -s $m && -s $OUT/eval/${name}_${method}.json ]]; then continue; fi
    if [[ $method == mlp ]]; then stage "$name: train mlp (grid $grid)"; else stage "$name: train $method"; fi
    "$LEARN" train --data "$data/train.csv" --inputs "$inputs" --outputs L --whorl "$w" --epoch "$e" \
      --method "$method" --grid "$grid" --seed 1 --threads "$THREADS" --out "$m" 2> "$OUT/models/${name}_${method}.log"
    tail -1 "$OUT/models/${name}_${method}.log" | cut -c1-200 >&2
    "$LEARN" evaluate --model "$m" --data "$data/test.csv" > "$OUT/eval/${name}_${method}.json"
  done
}
for w in 1 2 3; do for e in 1 2 3; do
  c=w${w}e${e}
  grid=$GRID_OTHERS
  [[ $c == w1e1 ]] && grid=$GRID_FIRST
  train_case "$c" "$OUT/data/$c" FL,LS,WS,AS,FD "$w" "$e" "$grid"
done; done
# The 1st/1st reproduction's other cells (the five-input per-bunch cell is w1e1 above).
train_case w1e1_4in "$OUT/data/w1e1" FL,LS,WS,AS 1 1 "$GRID_FIRST"
train_case w1e1_per_spikelet "$OUT/data/w1e1_per_spikelet" FL,LS,WS,AS,FD 1 1 "$GRID_FIRST"
train_case w1e1_per_spikelet_4in "$OUT/data/w1e1_per_spikelet" FL,LS,WS,AS 1 1 "$GRID_FIRST"

# 5. Tables, winners (by validation MSAE), shipping.
stage "tables"
SELECTION=$("$PY" - "$OUT" <<'PYEOF'
import json, sys
out = sys.argv[1]
methods = [("mlp", "MLP (grid)"), ("kernel-ridge", "kernel ridge"), ("kernel", "Nadaraya-Watson")]

def case(name):
    test, val, arch = {}, {}, ""
    for m, _ in methods:
        test[m] = json.load(open(f"{out}/eval/{name}_{m}.json"))
        header = json.load(open(f"{out}/models/{name}_{m}.json"))
        val[m] = header["metrics"]["msae_L"]
        if m == "mlp":
            a = header["architecture"]
            arch = f'{a["hidden_layers"]}x{a["neurons"]}, lr {header["training"]["details"]["learning_rate"]:g}'
    best = min(val, key=val.get)
    trivial = test["mlp"]["trivial_msae_L"]
    cells = [f'{100 * test[m]["msae_L"]:.2f}' + (" *" if m == best else "") for m, _ in methods]
    ratio = test[best]["msae_L"] / trivial if trivial > 0 else float("nan")
    return best, cells, trivial, arch, ratio

names = " | ".join(n for _, n in methods)
table = ["(a) 1st whorl / 1st epoch, the thesis's experiment (thesis: 2.6 % with FL, LS, WS, AS)", "",
         f"| inputs | first fruitlet drawn | {names} | mean predictor | chosen / mean | MLP chosen |",
         "|---|---|---|---|---|---|---|---|"]
for name, inputs, reading in [("w1e1_4in", "FL, LS, WS, AS", "per bunch"), ("w1e1", "FL, LS, WS, AS, FD", "per bunch"),
                              ("w1e1_per_spikelet_4in", "FL, LS, WS, AS", "per spikelet"),
                              ("w1e1_per_spikelet", "FL, LS, WS, AS, FD", "per spikelet")]:
    best, cells, trivial, arch, ratio = case(name)
    table.append(f"| {inputs} | {reading} | " + " | ".join(cells) + f" | {100 * trivial:.2f} | {ratio:.2f} | {arch} |")
table += ["", "(b) all nine combinations, FL, LS, WS, AS, FD (first fruitlet per bunch): the shipped models", "",
          f"| whorl / epoch | {names} | mean predictor | chosen / mean | MLP chosen |", "|---|---|---|---|---|---|---|"]
winners = []
for w in (1, 2, 3):
    for e in (1, 2, 3):
        best, cells, trivial, arch, ratio = case(f"w{w}e{e}")
        winners.append(f"w{w}e{e} {w} {e} {best}")
        table.append(f"| {w} / {e} | " + " | ".join(cells) + f" | {100 * trivial:.2f} | {ratio:.2f} | {arch} |")
open(f"{out}/table.md", "w").write("\n".join(table) + "\n")
print("\n".join(winners))
PYEOF
)
cat "$OUT/table.md"
echo "MSAE of L in % on the 200 test tuples; * = the method chosen (lowest validation MSAE); mean predictor = the training mean of L (the fixed length)."
if [[ "$SHIP" == 1 ]]; then
  mkdir -p "$MODELS"
  while read -r c w e best; do
    for ext in json weights.bin; do cp "$OUT/models/${c}_${best}.$ext" "$MODELS/thinning_w${w}_e${e}.$ext"; done
  done <<< "$SELECTION"
  # The header names its weights file: rewrite it to the shipped name.
  "$PY" - "$MODELS" <<'PYEOF'
import json, sys, glob, os
for p in sorted(glob.glob(f"{sys.argv[1]}/thinning_w*_e*.json")):
    h = json.load(open(p))
    h["weights"]["file"] = os.path.basename(p)[:-len(".json")] + ".weights.bin"
    open(p, "w").write(json.dumps(h, indent=2) + "\n")
PYEOF
  echo "shipped: $(ls "$MODELS"/thinning_w*_e*.json | tr '\n' ' ')"
fi

# 5b. What limits the error (1st/1st): kernel ridge with ground-truth inputs instead of the
#     perceived ones. (a) the true fruitlet load instead of the sonar's +-10 % estimate; (b) the
#     bunch model's hidden parameters that set L (spikelet length p10, fruitlets per spikelet p13,
#     first-fruitlet distance p14, mean fruitlet gap p16, fallout p17); (c) the task parameters
#     with the exact-reference FD (true_FD) instead of the perceived one: what FD's error costs.
stage "diagnostics: kernel ridge on ground-truth inputs (1st/1st)"
diag() {  # name inputs
  local m=$OUT/models/w1e1_diag_$1.json
  if [[ "$REUSE" != 1 || ! -s $OUT/eval/w1e1_diag_$1.json ]]; then
    "$LEARN" train --data "$OUT/data/w1e1/train.csv" --inputs "$2" --outputs L --whorl 1 --epoch 1 --method kernel-ridge \
      --seed 1 --out "$m" 2> "$OUT/models/w1e1_diag_$1.log"
    "$LEARN" evaluate --model "$m" --data "$OUT/data/w1e1/test.csv" > "$OUT/eval/w1e1_diag_$1.json"
  fi
  "$PY" -c "import json,sys; j=json.load(open(sys.argv[1])); print(f'1st/1st kernel ridge on {sys.argv[2]}: MSAE(L) {100*j[\"msae_L\"]:.2f} %')" \
    "$OUT/eval/w1e1_diag_$1.json" "$2"
}
diag true_load fruitlet_load,LS,WS,AS,FD
diag true_fd FL,LS,WS,AS,true_FD
diag hidden p10_spikelet_length_cm,p13_fruitlets_per_bottom_spikelet,p14_first_fruitlet_distance_cm,p16_mean_fruitlet_gap_cm,p17_fallout_probability

# 6. Fresh 1st/1st test set from a seed chosen at run time.
stage "fresh whorl 1 epoch 1 test set, seed $FRESH_SEED"
"$GEN" dataset --whorl 1 --epoch 1 --seed "$FRESH_SEED" --out "$OUT/data/fresh_w1e1" --train 0 --test 200 \
  --width "$WIDTH" --height "$HEIGHT" --threads "$THREADS" 2>&1 | tail -1 >&2
shipped=$MODELS/thinning_w1_e1.json
[[ "$SHIP" == 1 ]] || shipped=$OUT/models/w1e1_$(awk '$1 == "w1e1" {print $4}' <<< "$SELECTION").json
"$LEARN" evaluate --model "$shipped" --data "$OUT/data/fresh_w1e1/test.csv" > "$OUT/eval/fresh_w1e1.json"
"$PY" -c "import json,sys; j=json.load(open(sys.argv[1])); print(f'fresh 1st/1st test set (seed {sys.argv[2]}, 200 bunches): MSAE(L) {100*j[\"msae_L\"]:.2f} %, trivial {100*j[\"trivial_msae_L\"]:.2f} %')" \
  "$OUT/eval/fresh_w1e1.json" "$FRESH_SEED"
stage "done"
