#!/usr/bin/env bash
# Side-by-side speed of aoba-predict (burn 0.22.1, flex CPU) and the same models in PyTorch CPU.
#
# Runs the Rust bench (`aoba bench train --engine both`, i.e. burn then the native
# training engine, then `aoba bench infer --engine both`) and
# bench/pytorch_odelstm.py alternately, ROUNDS times (rust, python, rust, python, ...), each with 2 threads, then
# prints per case the median over rounds of each side's per-run medians, and the ratio
# burn / PyTorch in speed (training: samples/s ratio; inference: PyTorch ms / burn ms;
# > 1 means burn is faster).
#
# Usage (from the workspace root):
#   cargo build --release -p aoba-cli --features burn          # once (burn: the burn rows)
#   bash bench/compare.sh                                     # ROUNDS=3 by default
#   ROUNDS=3 BENCH_STEPS=15 AOBA=target/release/aoba \
#     PYTHON=/work/torch-venv/bin/python bash bench/compare.sh
#
# Before each run it waits (up to QUIET_WAIT=600 s) for the rest of the machine to use under
# QUIET_MAX=0.15 cores, and after each run it records how many cores other processes used
# meanwhile ($OUTDIR/load.txt); a run they disturbed (>= QUIET_MAX) is thrown away and run
# again (TRIES=8 at most). With 2 cores, a concurrent build slows both sides, and
# PyTorch's OpenMP threads far more than burn's rayon pool (see bench/README.md).
#
# The Rust side runs the built binary directly (what `cargo run --release -- bench train`
# runs) so that no cargo build can start in the middle of the measurement. Raw outputs go to $OUTDIR (default bench/out/).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
ROUNDS="${ROUNDS:-3}"
THREADS="${THREADS:-2}"
export BENCH_STEPS="${BENCH_STEPS:-15}"
AOBA="${AOBA:-$root/target/release/aoba}"
PYTHON="${PYTHON:-/work/torch-venv/bin/python}"
OUTDIR="${OUTDIR:-$here/out}"
QUIET_WAIT="${QUIET_WAIT:-600}"   # seconds to wait for a quiet machine before each run (0: don't)
TRIES="${TRIES:-8}"               # runs at most, per measurement, until one is not disturbed
QUIET_MAX="${QUIET_MAX:-0.15}"     # cores that other processes may use for it to count as quiet
mkdir -p "$OUTDIR"

[ -x "$AOBA" ] || { echo "no aoba binary at $AOBA (cargo build --release -p aoba-cli --features burn first)" >&2; exit 1; }
# The burn rows need a binary built with burn; the default build has only the native engine.
"$AOBA" bench train --engine burn --steps 1 --model track >/dev/null 2>&1 || { echo "$AOBA has no burn (build it with --features burn)" >&2; exit 1; }
rust_bench() {
    "$AOBA" bench train --steps "$BENCH_STEPS" && "$AOBA" bench infer --engine both --runs 50
}
export -f rust_bench; export AOBA
"$PYTHON" -c 'import torch' || { echo "no torch in $PYTHON" >&2; exit 1; }

export RAYON_NUM_THREADS="$THREADS" BENCH_THREADS="$THREADS"
export OMP_NUM_THREADS="$THREADS" MKL_NUM_THREADS="$THREADS"

echo "# $(date -u +%FT%TZ)  rounds=$ROUNDS threads=$THREADS BENCH_STEPS=$BENCH_STEPS"
echo "# rust:   $AOBA bench train|infer"
echo "# python: $PYTHON ($("$PYTHON" -c 'import torch; print("torch", torch.__version__)'))"
# Busy and idle CPU ticks of the whole machine (USER_HZ).
stat_ticks() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9, $5+$6}' /proc/stat; }
hz="$(getconf CLK_TCK)"

# Waits (at most QUIET_WAIT s) until the rest of the machine uses under QUIET_MAX cores,
# sampled over 3 s, so that a concurrent build does not distort a run.
wait_quiet() {
    local waited=0 a b busy="?"
    [ "$QUIET_WAIT" -gt 0 ] || return 0
    while [ "$waited" -lt "$QUIET_WAIT" ]; do
        a=($(stat_ticks)); sleep 3; b=($(stat_ticks)); waited=$((waited + 3))
        busy=$(awk -v d="$((b[0] - a[0]))" -v hz="$hz" 'BEGIN{printf "%.2f", d / hz / 3}')
        if awk -v x="$busy" -v m="$QUIET_MAX" 'BEGIN{exit !(x < m)}'; then return; fi
    done
    echo "# (machine still busy after ${QUIET_WAIT}s: ${busy} cores in use; running anyway)"
}

# run_measured LABEL OUTFILE CMD...: runs CMD, writes its stdout to OUTFILE, and records how
# many cores other processes used on average during the run. A run during which they used
# QUIET_MAX cores or more is discarded and repeated (at most TRIES runs in all; the last
# one is kept and marked "(loaded)" in load.txt).
run_measured() {
    local label="$1" out="$2"; shift 2
    local a b u s e other try
    for try in $(seq 1 "$TRIES"); do
        wait_quiet
        a=($(stat_ticks))
        /usr/bin/time -f "%U %S %e" -o "$OUTDIR/.time" "$@" > "$out"
        b=($(stat_ticks))
        read -r u s e < "$OUTDIR/.time"
        other=$(awk -v busy="$((b[0] - a[0]))" -v hz="$hz" -v u="$u" -v s="$s" -v e="$e" \
            'BEGIN{o = (busy / hz - u - s) / e; if (o < 0) o = 0; printf "%.2f", o}')
        if awk -v x="$other" -v m="$QUIET_MAX" 'BEGIN{exit !(x < m)}'; then
            cat "$out"
            echo "# $label: wall $e s, own CPU $(awk -v u="$u" -v s="$s" 'BEGIN{print u+s}') s, other processes $other cores on average (try $try)" \
                | tee -a "$OUTDIR/load.txt"
            return
        fi
        echo "# $label: discarded try $try, other processes used $other cores" | tee -a "$OUTDIR/load.txt"
    done
    cat "$out"
    echo "# $label: (loaded) kept try $TRIES, other processes $other cores on average" | tee -a "$OUTDIR/load.txt"
}

: > "$OUTDIR/load.txt"
echo "# uptime before: $(uptime)"
for r in $(seq 1 "$ROUNDS"); do
    echo "# round $r: burn"
    run_measured "round $r burn" "$OUTDIR/rust_$r.txt" bash -c rust_bench
    echo "# round $r: pytorch"
    run_measured "round $r pytorch" "$OUTDIR/torch_$r.txt" "$PYTHON" "$here/pytorch_odelstm.py"
done
echo "# uptime after:  $(uptime)"

# Lines: "train  <name...> <ms> ms/step  <sps> samples/s",
#        "infer  <name...> <ms> ms / 99 instants (median of 50)" (burn and PyTorch) and
#        "train-native  <name...> <ms> ms/step  <sps> samples/s" (aoba's native training engine),
#        "infer-native  <name...> <ms> ms / 99 instants ..." (aoba's native engine).
"$PYTHON" - "$OUTDIR" "$ROUNDS" <<'EOF'
import re, statistics, sys
outdir, rounds = sys.argv[1], int(sys.argv[2])
tr = re.compile(r"^train\s+(.+?)\s+([\d.]+) ms/step\s+([\d.]+) samples/s")
trn = re.compile(r"^train-native\s+(.+?)\s+([\d.]+) ms/step\s+([\d.]+) samples/s")
inf = re.compile(r"^infer\s+(.+?)\s+([\d.]+) ms / 99 instants")
nat = re.compile(r"^infer-native\s+(.+?)\s+([\d.]+) ms / 99 instants")
data = {}  # (kind, side, name) -> list of values over rounds
for side, prefix in (("burn", "rust"), ("torch", "torch")):
    for r in range(1, rounds + 1):
        for line in open(f"{outdir}/{prefix}_{r}.txt"):
            if m := tr.match(line):
                data.setdefault(("train", side, m[1]), []).append(float(m[3]))
            elif m := trn.match(line):
                data.setdefault(("train", "native", m[1]), []).append(float(m[3]))
            elif m := inf.match(line):
                data.setdefault(("infer", side, m[1]), []).append(float(m[2]))
            elif m := nat.match(line):
                data.setdefault(("infer", "native", m[1]), []).append(float(m[2]))
names = []
for (_, _, n) in data:
    if n not in names:
        names.append(n)
med = lambda k: statistics.median(data[k]) if k in data else float("nan")
spread = lambda k: (f"{min(data[k]):.4g}-{max(data[k]):.4g}" if k in data else "-")
print()
print(f"Training, batch 32, P=10, K=9 (samples/s, median of {rounds} runs; each run a median of the timed steps)")
print(f"| model | burn flex | aoba native | PyTorch | burn / PyTorch | native / PyTorch |")
print(f"|---|---:|---:|---:|---:|---:|")
for n in names:
    b, v, t = med(("train", "burn", n)), med(("train", "native", n)), med(("train", "torch", n))
    print(f"| {n} | {b:.0f} ({spread(('train','burn',n))}) | {v:.0f} ({spread(('train','native',n))}) "
          f"| {t:.0f} ({spread(('train','torch',n))}) | {b / t:.2f}x | {v / t:.2f}x |")
print()
print(f"Single-user inference, 10 pilots, 99 instants (ms per call, median of {rounds} runs of median-of-50)")
print(f"| model | burn flex | aoba native | PyTorch | burn speed / PyTorch | native speed / PyTorch |")
print(f"|---|---:|---:|---:|---:|---:|")
for n in names:
    b, v, t = med(("infer", "burn", n)), med(("infer", "native", n)), med(("infer", "torch", n))
    print(f"| {n} | {b:.3f} ({spread(('infer','burn',n))}) | {v:.4f} ({spread(('infer','native',n))}) "
          f"| {t:.3f} ({spread(('infer','torch',n))}) | {t / b:.2f}x | {t / v:.1f}x |")
EOF
