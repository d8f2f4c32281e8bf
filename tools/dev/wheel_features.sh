#!/usr/bin/env bash
# Prints every dependency whose features differ between `cargo test --workspace`
# and the Python wheel's build (`-p aoba-py`). The tests build aoba-predict with
# burn and the wheel without it: expect aoba-predict's `burn` and features that
# burn turns on (gemm's f16, half, hashbrown, ...), and nothing else.
set -euo pipefail
cd "$(dirname "$0")/../.."
tree() { cargo tree "$@" -f "{p}|{f}" --prefix none 2>/dev/null | sed 's/ (\*)//; s/ (proc-macro)//' | sort -u; }
python3 - <(tree --workspace -e normal,build,dev) <(tree -p aoba-py -e normal,build) <<'PY'
import sys
def load(p):
    d = {}
    for line in open(p):
        if "|" in line:
            name, feats = line.strip().split("|", 1)
            d.setdefault(name, set()).update(f for f in feats.split(",") if f)
    return d
ws, py = load(sys.argv[1]), load(sys.argv[2])
for k in sorted(py):
    if k in ws and ws[k] != py[k]:
        print(k, "tests only:", sorted(ws[k] - py[k]), "wheel only:", sorted(py[k] - ws[k]))
PY
