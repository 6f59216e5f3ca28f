#!/usr/bin/env bash
# Coverage of the stated errors (README "Seed ensembles: coverage and bias"): K independent short
# ensembles (3 seeds, 5 + 10 cycles each, disjoint seeds) of reports/uncertainty/scene.toml
# against one long reference (8 other seeds, 20 + 200 cycles). Counts how often the stated 68 %
# interval b ± b_stderr of a short ensemble holds the reference (it should in 55–80 % of cases),
# and how far the short means lie from it on average (the bias).
#
#   bash reports/uncertainty/coverage.sh            # from the project root; K = 40
#   K=24 bash reports/uncertainty/coverage.sh       # fewer short ensembles
#
# Writes reports/uncertainty/coverage.jsonl (one simulate --json record per ensemble, with
# "role": "reference" or "short") and prints the coverage, the bias and the wall time; exits
# non-zero when the coverage lies outside 55–80 %.
set -euo pipefail
cd "$(dirname "$0")/../.."
K=${K:-40}
OUT=reports/uncertainty/coverage.jsonl
cargo build --release --quiet
BIN=target/release/damper
SCENE=reports/uncertainty/scene.toml
: >"$OUT"
start=$(date +%s)
"$BIN" simulate "$SCENE" --seeds 8 --seed 1001 --cycles-skip 20 --cycles-avg 200 --json \
  | python3 -c 'import json,sys; d=json.load(sys.stdin); d["role"]="reference"; print(json.dumps(d))' >>"$OUT"
for k in $(seq 0 $((K - 1))); do
  "$BIN" simulate "$SCENE" --seeds 3 --seed $((1 + 3 * k)) --json \
    | python3 -c 'import json,sys; d=json.load(sys.stdin); d["role"]="short"; print(json.dumps(d))' >>"$OUT"
done
end=$(date +%s)
python3 - "$OUT" $((end - start)) <<'PY'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
ref = next(r for r in rows if r["role"] == "reference")
short = [r for r in rows if r["role"] == "short"]
b0, e0 = ref["b"], ref["b_stderr"]
hit = sum(abs(r["b"] - b0) <= r["b_stderr"] for r in short)
hit2 = sum(abs(r["b"] - b0) <= math.hypot(r["b_stderr"], e0) for r in short)
within = [r["b_stderr_within"] for r in short]
seeds = [r["b_stderr_seeds"] for r in short]
bias = sum(r["b"] for r in short) / len(short) - b0
spread = (sum((r["b"] - b0 - bias) ** 2 for r in short) / (len(short) - 1)) ** 0.5
stated = sum(r["b_stderr"] for r in short) / len(short)
steady = sum(1 for r in short if r["steady"])
print(f"reference: b = {b0:.4f} ± {e0:.4f} 1/s (8 seeds, 20 + 200 cycles; steady: {ref['steady']})")
print(f"{len(short)} short ensembles (3 seeds, 5 + 10 cycles; {steady} steady):")
print(f"  stated 68 % interval holds the reference in {hit}/{len(short)} = {100*hit/len(short):.0f} % (with the reference's error added: {100*hit2/len(short):.0f} %)")
print(f"  mean stated error {stated:.4f}; spread of the short means {spread:.4f} (ratio {spread/stated:.2f})")
print(f"  bias of the short means: {bias:+.4f} 1/s = {bias/ (spread/len(short)**0.5):+.1f} standard errors of their mean")
print(f"  error parts (mean): between seeds {sum(seeds)/len(seeds):.4f}, within runs {sum(within)/len(within):.4f}")
print(f"  wall time {sys.argv[2]} s")
ok = 0.55 <= hit / len(short) <= 0.80
print(("PASS" if ok else "FAIL") + f": coverage {100*hit/len(short):.0f} % (wanted 55–80 %)")
sys.exit(0 if ok else 1)
PY
