#!/usr/bin/env bash
# Side-by-side speed of aoba-predict (its native engine, and burn 0.22.1 flex CPU when the
# binary has it) and the same models in PyTorch CPU.
#
# Each round runs four measurements one after the other (ROUNDS rounds, 2 threads each):
#   1. aoba fp32:       `aoba bench train` (burn too, if built with it), `aoba bench infer`;
#   2. aoba bf16:       `aoba bench train --engine native --precision bf16` (bf16 operands,
#                       FP32 sums; skipped, with the reason, on a CPU without AVX512_BF16);
#   3. pytorch fp32:    bench/pytorch_odelstm.py;
#   4. pytorch autocast: bench/pytorch_odelstm.py --autocast train
#                       (torch.autocast("cpu", dtype=torch.bfloat16)).
# Then it prints per case the median over rounds of each side's per-run medians, the
# ratios to PyTorch's best CPU setting (the faster of fp32 and autocast, per model), and
# each side's achieved GFLOP/s and share of the CPU's peak. The FLOPs are counted from
# the layer sizes (2 m n k per product; the forward's, times 3 for the backward's two
# products per layer; element-wise work not counted). The peaks:
#   FP32 = cores x GHz x FMA units x FP32 lanes per unit x 2 (an FMA is 2 flops)
#   BF16 = FP32 x 2 (vdpbf16ps: two bf16 products and their sums per FP32 lane)
# with the cores from `nproc`, the clock from the first "cpu MHz" of /proc/cpuinfo (or
# CPU_GHZ=...), FMA_UNITS=2 and LANES=8 (Zen 4: two FMA pipes 256 bits wide, AVX-512 in
# two halves): set them for another CPU.
#
# Usage (from the workspace root):
#   cargo build --release -p aoba-cli                          # once (--features burn: burn rows too)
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

[ -x "$AOBA" ] || { echo "no aoba binary at $AOBA (cargo build --release -p aoba-cli first)" >&2; exit 1; }
# The burn rows need a binary built with burn; without it only the native engine runs.
ENGINE=native
if "$AOBA" bench train --engine burn --steps 1 --model track >/dev/null 2>&1; then ENGINE=both; fi
BF16=1
"$AOBA" bench train --engine native --precision bf16 --steps 1 --model track >/dev/null 2>"$OUTDIR/.bf16err" || BF16=0
rust_bench() {
    "$AOBA" bench train --engine "$ENGINE" --steps "$BENCH_STEPS" && "$AOBA" bench infer --engine "$ENGINE" --runs 50
}
rust_bf16() {
    "$AOBA" bench train --engine native --precision bf16 --steps "$BENCH_STEPS"
}
export -f rust_bench rust_bf16; export AOBA ENGINE
"$PYTHON" -c 'import torch' || { echo "no torch in $PYTHON" >&2; exit 1; }

export RAYON_NUM_THREADS="$THREADS" BENCH_THREADS="$THREADS"
export OMP_NUM_THREADS="$THREADS" MKL_NUM_THREADS="$THREADS"

echo "# $(date -u +%FT%TZ)  rounds=$ROUNDS threads=$THREADS BENCH_STEPS=$BENCH_STEPS"
echo "# rust:   $AOBA bench train|infer (engines: $ENGINE; bf16: $([ "$BF16" = 1 ] && echo yes || echo "no: $(cat "$OUTDIR/.bf16err")"))"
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
    echo "# round $r: aoba fp32"
    run_measured "round $r aoba fp32" "$OUTDIR/rust_$r.txt" bash -c rust_bench
    : > "$OUTDIR/rustbf16_$r.txt"
    if [ "$BF16" = 1 ]; then
        echo "# round $r: aoba bf16"
        run_measured "round $r aoba bf16" "$OUTDIR/rustbf16_$r.txt" bash -c rust_bf16
    fi
    echo "# round $r: pytorch fp32"
    run_measured "round $r pytorch fp32" "$OUTDIR/torch_$r.txt" "$PYTHON" "$here/pytorch_odelstm.py"
    echo "# round $r: pytorch autocast"
    run_measured "round $r pytorch autocast" "$OUTDIR/torchamp_$r.txt" "$PYTHON" "$here/pytorch_odelstm.py" --autocast train
done
echo "# uptime after:  $(uptime)"

# Lines: "train  <name...> <ms> ms/step  <sps> samples/s" (burn and PyTorch),
#        "train-native <name...>", "train-native-bf16 <name...>" (aoba's native engine),
#        "train-autocast <name...>" (PyTorch under autocast),
#        "infer  <name...> <ms> ms / 99 instants (median of 50)" (burn and PyTorch),
#        "infer-native  <name...> <ms> ms / 99 instants ..." (aoba's native engine).
GHZ="${CPU_GHZ:-$(awk -F: '/^cpu MHz/{printf "%.4f", $2 / 1000; exit}' /proc/cpuinfo)}"
"$PYTHON" - "$OUTDIR" "$ROUNDS" "$(nproc)" "$GHZ" "${FMA_UNITS:-2}" "${LANES:-8}" <<'EOF'
import re, statistics, sys
outdir, rounds = sys.argv[1], int(sys.argv[2])
cores, ghz, units, lanes = int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
tr = re.compile(r"^(train|train-native|train-native-bf16|train-autocast)\s+(.+?)\s+([\d.]+) ms/step\s+([\d.]+) samples/s")
inf = re.compile(r"^(infer|infer-native)\s+(.+?)\s+([\d.]+) ms / 99 instants")
side_of = {("rust", "train"): "burn", ("rust", "train-native"): "native",
           ("rustbf16", "train-native-bf16"): "native bf16",
           ("torch", "train"): "torch", ("torchamp", "train-autocast"): "torch autocast",
           ("rust", "infer"): "burn", ("rust", "infer-native"): "native", ("torch", "infer"): "torch"}
data = {}  # (kind, side, name) -> list of values over rounds
names = []
for prefix in ("rust", "rustbf16", "torch", "torchamp"):
    for r in range(1, rounds + 1):
        try:
            lines = open(f"{outdir}/{prefix}_{r}.txt").read().splitlines()
        except FileNotFoundError:
            continue
        for line in lines:
            if m := tr.match(line):
                kind, tag, name, value = "train", m[1], m[2], float(m[4])
            elif m := inf.match(line):
                kind, tag, name, value = "infer", m[1], m[2], float(m[3])
            else:
                continue
            side = side_of.get((prefix, tag))
            if side is None:
                continue
            data.setdefault((kind, side, name), []).append(value)
            if name not in names:
                names.append(name)
nan = float("nan")
med = lambda k: statistics.median(data[k]) if k in data else nan
spread = lambda k: (f"{min(data[k]):.4g}-{max(data[k]):.4g}" if k in data else "-")
cell = lambda k, f: (f"{f.format(med(k))} ({spread(k)})" if k in data else "-")
ratio = lambda a, b, f="{:.2f}": ("-" if a != a or b != b else f.format(a / b) + "x")


def mflop(name):
    """GEMM MFLOP of one training sample (P=10, K=9, Euler x 3): 3x the forward products."""
    p, k, sub = 10, 9, 3
    if "Q=64" in name:
        beams, channels, h = 64, [64, 256, 256], 256
    else:
        beams, channels, h = 11, [32, 64], 64
    fwd, width, cin = 0, beams, 2
    for cout in channels:
        width = (width + 2 - 3) // 3 + 1
        fwd += 2 * p * width * cout * cin * 3
        cin = cout
    fwd += 2 * p * cin * 4 * h + 2 * (p - 1) * h * 4 * h
    if name.startswith("ode-lstm"):
        fwd += 2 * 2 * p * k * sub * h * h + 2 * p * k * h * beams
    else:
        fwd += 2 * p * h * beams
    return 3 * fwd / 1e6


peak32 = cores * ghz * units * lanes * 2
peak16 = 2 * peak32
sides = ["burn", "native", "native bf16", "torch", "torch autocast"]
print()
print(f"Training, batch 32, P=10, K=9 (samples/s, median of {rounds} runs; each run a median of the timed steps)")
print("| model | burn flex | aoba native fp32 | aoba native bf16 | PyTorch fp32 | PyTorch autocast bf16 | "
      "native fp32 / PyTorch best | native bf16 / PyTorch best | bf16 / fp32 |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in names:
    v = {s: med(("train", s, n)) for s in sides}
    best = max((x for x in (v["torch"], v["torch autocast"]) if x == x), default=nan)
    print(f"| {n} | " + " | ".join(cell(("train", s, n), "{:.0f}") for s in sides)
          + f" | {ratio(v['native'], best)} | {ratio(v['native bf16'], best)} | {ratio(v['native bf16'], v['native'])} |")
print("(PyTorch best: the faster of its fp32 and autocast medians, per model.)")
print()
print("Achieved GFLOP/s (samples/s x GEMM MFLOP per sample, forward + backward) and share of the peak")
print(f"FP32 peak {peak32:.0f} GFLOP/s = {cores} cores x {ghz:.3f} GHz (/proc/cpuinfo cpu MHz) x {units} FMA units "
      f"x {lanes} lanes x 2; BF16 dot-product peak {peak16:.0f} GFLOP/s (x 2: two products per lane).")
print("| model | MFLOP/sample | " + " | ".join(sides) + " |")
print("|---|---:|" + "---:|" * len(sides))
for n in names:
    f = mflop(n)
    cells = []
    for s in sides:
        sps = med(("train", s, n))
        if sps != sps:
            cells.append("-")
            continue
        g = sps * f / 1e3
        bf = s in ("native bf16", "torch autocast")
        peak = peak16 if bf else peak32
        cells.append(f"{g:.1f} ({100 * g / peak:.0f}% of {'BF16' if bf else 'FP32'}, {100 * g / peak32:.0f}% of FP32)"
                     if bf else f"{g:.1f} ({100 * g / peak:.0f}% of FP32)")
    print(f"| {n} | {f:.1f} | " + " | ".join(cells) + " |")
print()
print(f"Single-user inference, 10 pilots, 99 instants (ms per call, median of {rounds} runs of median-of-50)")
print("| model | burn flex | aoba native | PyTorch | burn speed / PyTorch | native speed / PyTorch |")
print("|---|---:|---:|---:|---:|---:|")
for n in names:
    b, v, t = med(("infer", "burn", n)), med(("infer", "native", n)), med(("infer", "torch", n))
    print(f"| {n} | {cell(('infer','burn',n), '{:.3f}')} | {cell(('infer','native',n), '{:.4f}')} "
          f"| {cell(('infer','torch',n), '{:.3f}')} | {ratio(t, b)} | {ratio(t, v, '{:.1f}')} |")
EOF
