#!/usr/bin/env bash
# Reproduces the soft-ball throwing experiment (thesis 5.1.1, 5.2.1, 6.1, Appendix III; issue 7):
# datasets for both flight models, the grid-searched MLP (grid `throwing`), kernel regression
# (Nadaraya-Watson and kernel ridge) and two baselines (geometric guess, linear regression) for every
# training set size; Table 9 and figure 14 regenerated (CSV, Markdown, PNG) beside the thesis's numbers.
#
#   bench/throwing/reproduce.sh [--out DIR] [--sizes 8,27,...,1000] [--threads N] [--seed S] [--bin DIR]
#
# Defaults: --out build/throwing, all nine thesis sizes, --threads 2, --seed 1, --bin build/bin
# (build first: cmake --build build --target datethin-learn throw_dataset throw_movement).
# The same seed gives the same files (the MLP grid search is deterministic for any thread count).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/build/throwing"
sizes="8,27,64,125,216,343,512,729,1000"
threads=2
seed=1
bin="$root/build/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "reproduce.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
for p in datethin-learn throw_dataset throw_movement; do
  [ -x "$bin/$p" ] || { echo "reproduce.sh: $bin/$p missing; build it first" >&2; exit 2; }
done
py=/usr/bin/python3
started=$(date +%s)
mkdir -p "$out/data" "$out/models" "$out/predictions" "$out/logs"

echo "== datasets (seed $seed, sizes $sizes)" >&2
"$bin/throw_dataset" --out "$out/data" --seed "$seed" --sizes "$sizes" --threads "$threads"

results="$out/results.csv"
echo "model,method,size,learning_rate,hidden_layers,neurons,mae_beta_deg,msae_h,msae_R,movement_msae_r,movement_mae_alpha_deg,failed_throws,n,seconds" > "$results"

# hyperparameters chosen by the grid search, from the model header
hyper() {
  "$py" - "$1" <<'EOF'
import json, sys
h = json.load(open(sys.argv[1]))
d = h["training"]["details"]
if d.get("method") == "mlp":
    a = h["architecture"]
    print("%g,%d,%d" % (d["learning_rate"], a["hidden_layers"], a["neurons"]))
else:
    print(",,")
EOF
}

IFS=',' read -r -a size_list <<< "$sizes"
for model in ballistic adapted; do
  test="$out/data/${model}_test.csv"
  for n in "${size_list[@]}"; do
    train="$out/data/${model}_train_${n}.csv"
    for method in mlp kernel kernel-ridge geometric linear; do
      t0=$(date +%s%N)
      tag="${model}_${method}_${n}"
      pred="$out/predictions/$tag.csv"
      hp=",,"
      case "$method" in
        mlp|kernel|kernel-ridge)
          extra=()
          [ "$method" = mlp ] && extra=(--grid throwing)
          "$bin/datethin-learn" train --data "$train" --inputs r,alpha --outputs beta,h,R --task throwing \
            --method "$method" "${extra[@]}" --seed "$seed" --threads "$threads" \
            --out "$out/models/$tag.json" 2> "$out/logs/$tag.train.log"
          "$bin/datethin-learn" predict --model "$out/models/$tag.json" --data "$test" --out "$pred"
          hp=$(hyper "$out/models/$tag.json")
          ;;
        geometric|linear)
          "$bin/throw_movement" baseline --kind "$method" --train "$train" --test "$test" --out "$pred"
          ;;
      esac
      row=$("$bin/throw_movement" score --model "$model" --test "$test" --predictions "$pred" --threads "$threads" \
            2> "$out/logs/$tag.score.log")
      t1=$(date +%s%N)
      secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", (b - a) / 1e9 }')
      echo "$model,$method,$n,$hp,$row,$secs" >> "$results"
      echo "$model $method $n: $hp $row (${secs} s)" >&2
    done
  done
done

echo "== Table 9 and figure 14" >&2
"$py" - "$results" "$here/thesis_table9.csv" "$out" <<'EOF'
import csv, sys, os
results, thesis_path, out = sys.argv[1:4]
rows = list(csv.DictReader(open(results)))
thesis = {(r["model"], r["size"]): r for r in csv.DictReader(l for l in open(thesis_path) if not l.startswith("#"))}
# Table 9: the MLP rows, ours beside the thesis's
with open(os.path.join(out, "table9.csv"), "w") as f:
    w = csv.writer(f)
    w.writerow(["model", "size", "learning_rate", "hidden_layers", "neurons", "mae_beta_deg", "msae_h", "msae_R",
                "thesis_learning_rate", "thesis_hidden_layers", "thesis_neurons", "thesis_mae_beta_deg",
                "thesis_msae_h", "thesis_msae_R"])
    md = ["| model | size | lr | layers | neurons | MAE beta [deg] | MSAE h | MSAE R | thesis lr / layers / neurons | thesis MAE beta | thesis MSAE h | thesis MSAE R |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["method"] != "mlp":
            continue
        t = thesis.get((r["model"], r["size"]), {})
        w.writerow([r["model"], r["size"], r["learning_rate"], r["hidden_layers"], r["neurons"], r["mae_beta_deg"],
                    r["msae_h"], r["msae_R"], t.get("learning_rate", ""), t.get("hidden_layers", ""), t.get("neurons", ""),
                    t.get("mae_beta_deg", ""), t.get("msae_h", ""), t.get("msae_R", "")])
        md.append("| %s | %s | %s | %s | %s | %.3f | %.3f | %.3f | %s / %s / %s | %s | %s | %s |" % (
            r["model"], r["size"], r["learning_rate"], r["hidden_layers"], r["neurons"], float(r["mae_beta_deg"]),
            float(r["msae_h"]), float(r["msae_R"]), t.get("learning_rate", "-"), t.get("hidden_layers", "-"),
            t.get("neurons", "-"), t.get("mae_beta_deg", "-"), t.get("msae_h", "-"), t.get("msae_R", "-")))
    open(os.path.join(out, "table9.md"), "w").write("\n".join(md) + "\n")
# Figure 14: movement error per model, method and size (one row each)
with open(os.path.join(out, "figure14.csv"), "w") as f:
    w = csv.writer(f)
    w.writerow(["model", "method", "size", "movement_msae_r", "movement_mae_alpha_deg", "failed_throws"])
    for r in rows:
        w.writerow([r["model"], r["method"], r["size"], r["movement_msae_r"], r["movement_mae_alpha_deg"], r["failed_throws"]])
# gnuplot data blocks: one file per (model, method)
dat = {}
for r in rows:
    dat.setdefault((r["model"], r["method"]), []).append("%s %s %s\n" % (r["size"], r["movement_msae_r"], r["movement_mae_alpha_deg"]))
for (model, method), lines in dat.items():
    open(os.path.join(out, "fig14_%s_%s.dat" % (model, method)), "w").write("".join(lines))
md = ["| model | method | " + " | ".join("N=%s" % s for s in sorted({int(r["size"]) for r in rows})) + " |"]
sizes = sorted({int(r["size"]) for r in rows})
md.append("|---|---|" + "---|" * len(sizes))
for model in ("ballistic", "adapted"):
    for method in ("mlp", "kernel", "kernel-ridge", "geometric", "linear"):
        cells = []
        for s in sizes:
            m = [r for r in rows if r["model"] == model and r["method"] == method and int(r["size"]) == s]
            cells.append("%.1f %% / %.2f deg" % (100 * float(m[0]["movement_msae_r"]), float(m[0]["movement_mae_alpha_deg"])) if m else "-")
        md.append("| %s | %s | %s |" % (model, method, " | ".join(cells)))
open(os.path.join(out, "figure14.md"), "w").write("\n".join(md) + "\n")
EOF
if command -v gnuplot > /dev/null; then
  gnuplot <<EOF
set terminal pngcairo size 1400,1000 font ",11"
set output "$out/figure14.png"
set multiplot layout 2,2 title "Movement error vs training set size (thesis figure 14); dashed: the thesis's converged values"
set logscale x
set grid
set key top right
set xlabel "training set size"
do for [m in "ballistic adapted"] {
  set title m." model: landing angle alpha"
  set ylabel "MAE alpha [deg]"
  thesis = (m eq "ballistic") ? 1.0 : 2.0
  plot for [meth in "mlp kernel kernel-ridge geometric linear"] "$out/fig14_".m."_".meth.".dat" using 1:3 with linespoints title meth, \
       thesis with lines dt 2 lc rgb "black" title "thesis (N >= 500)"
}
do for [m in "ballistic adapted"] {
  set title m." model: landing radius r"
  set ylabel "MSAE r [%]"
  thesis = (m eq "ballistic") ? 3.0 : 12.0
  plot for [meth in "mlp kernel kernel-ridge geometric linear"] "$out/fig14_".m."_".meth.".dat" using 1:(100*\$2) with linespoints title meth, \
       thesis with lines dt 2 lc rgb "black" title "thesis (N >= 500)"
}
unset multiplot
EOF
  echo "wrote $out/figure14.png" >&2
else
  echo "reproduce.sh: gnuplot not installed (deploy/install-deps.sh installs gnuplot-nox): no figure14.png" >&2
fi
ended=$(date +%s)
echo "== done in $((ended - started)) s: $results, $out/table9.{csv,md}, $out/figure14.{csv,md,png}" >&2
