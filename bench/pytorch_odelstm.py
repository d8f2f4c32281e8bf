#!/usr/bin/env python3
"""PyTorch CPU twin of `aoba bench train|infer` (crates/aoba-predict/src/bench.rs; burn 0.22.1, flex).

Same architectures as `crates/aoba-predict/src/{extractor,cell,ode,model,lstm_baseline}.rs`:

- input BatchNorm2d(2) on pilots [B, 2, P, beams]; per conv layer Conv2d(kernel (1,3),
  stride (1,3), padding (0,1)) -> BatchNorm2d -> ReLU; mean over the beam axis ->
  features [B, P, C].  Tracking S=11: 2 -> 32 -> 64; scanning Q=64: 2 -> 64 -> 256 -> 256.
- nn.LSTMCell (hidden 64 / 256), zero initial state, one step per pilot.
- ODE-LSTM: after each pilot the hidden state is carried by ds/dt = f(s),
  f = Linear(h,h) -> tanh -> Linear(h,h), explicit Euler with 3 sub-steps per chained
  query interval (all B*P periods integrated together as one [B*P, h] problem);
  dropout 0.3 -> Linear(h, beams).
- LSTM baseline: one output per period (dropout 0.3 -> Linear), held for all K queries.

Measurements (same as the Rust bench):

- training: forward + loss (cross-entropy summed over periods and instants, averaged over
  the batch) + backward + Adam step (lr 1e-4), batch 32, P=10 pilots, K=9 sorted uniform
  query offsets, random normal pilots and random labels; host->tensor conversion inside the
  timed region (as `HostBatch::to_tensors` is in Rust); 2 warm-up steps, then the median of
  BENCH_STEPS (default 15) steps, printed as ms/step and samples/s;
- inference: single user, batch 1, 10 pilots, 99 offsets i/100 of the last period,
  eval mode + torch.no_grad, softmax, copy back to numpy and argmax (as
  `SingleUserPredictor::predict` does); 3 warm-up calls, then the median of 50 calls.

Threads: torch.set_num_threads(BENCH_THREADS, default 2), the size of the rayon pool that
burn's flex backend uses on this 2-core machine (compare.sh sets RAYON_NUM_THREADS=2).

Install (only PyPI is reachable here, so this is the PyPI wheel, CUDA libraries included,
~4 GB; they are never loaded on a CPU-only machine):

    python3 -m venv /work/torch-venv
    /work/torch-venv/bin/pip install torch numpy

Run:

    /work/torch-venv/bin/python bench/pytorch_odelstm.py            # all 8 measurements
    BENCH_STEPS=15 BENCH_THREADS=2 /work/torch-venv/bin/python bench/pytorch_odelstm.py
    /work/torch-venv/bin/python bench/pytorch_odelstm.py train|infer   # one half only
    /work/torch-venv/bin/python bench/pytorch_odelstm.py split         # fwd/bwd/Adam ms
    /work/torch-venv/bin/python bench/pytorch_odelstm.py profile       # op table, scanning
    /work/torch-venv/bin/python bench/pytorch_odelstm.py --autocast [train|infer]

--autocast runs the same measurements with the forward pass (training: forward and loss;
the backward follows autocast's casts; inference: the whole call) under
torch.autocast("cpu", dtype=torch.bfloat16), PyTorch's own BF16 CPU setting; its lines
are tagged `train-autocast` and `infer-autocast`.

Output lines have the same format as the Rust bench (`train  <name> <ms> ms/step <n>
samples/s`, `infer  <name> <ms> ms / 99 instants (median of 50)`), so bench/compare.sh
parses both alike.
"""

import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F


# ---------------------------------------------------------------------------------------
# Model
# ---------------------------------------------------------------------------------------


class Extractor(nn.Module):
    """BatchNorm2d on the input, conv (1,k) stack over the beam axis, mean over beams."""

    def __init__(self, num_beams, channels, in_channels=2, kernel=3, stride=3, padding=1,
                 eps=1e-5, momentum=0.1):
        super().__init__()
        self.num_beams = num_beams
        self.input_norm = nn.BatchNorm2d(in_channels, eps=eps, momentum=momentum)
        convs, norms = [], []
        c_in = in_channels
        for c_out in channels:
            convs.append(nn.Conv2d(c_in, c_out, kernel_size=(1, kernel), stride=(1, stride),
                                   padding=(0, padding)))
            norms.append(nn.BatchNorm2d(c_out, eps=eps, momentum=momentum))
            c_in = c_out
        self.convs = nn.ModuleList(convs)
        self.norms = nn.ModuleList(norms)
        self.feature_size = c_in

    def forward(self, pilots):  # [B, 2, P, W] -> [B, P, C]
        x = self.input_norm(pilots)
        for conv, bn in zip(self.convs, self.norms):
            x = F.relu(bn(conv(x)))
        return x.mean(dim=3).transpose(1, 2)


def lstm_sequence(cell, feats):
    """LSTMCell over feats [B, P, F] from the zero state -> ([B, P, h], last h)."""
    b, p, _ = feats.shape
    h = c = None
    outs = []
    for t in range(p):
        h, c = cell(feats[:, t], None if h is None else (h, c))
        outs.append(h)
    return torch.stack(outs, 1), h


class OdeFunc(nn.Module):
    def __init__(self, state, hidden):
        super().__init__()
        self.inner = nn.Linear(state, hidden)
        self.outer = nn.Linear(hidden, state)

    def forward(self, s):
        return self.outer(torch.tanh(self.inner(s)))


def integrate_queries(f, sub_steps, s0, offsets):
    """Euler from s0 [R, h] through chained offsets [R, K] -> states [R, K, h]."""
    k = offsets.shape[1]
    dts = torch.cat([offsets[:, :1], offsets[:, 1:] - offsets[:, :-1]], 1)
    hs = dts / sub_steps  # [R, K]
    s = s0
    outs = []
    for q in range(k):
        hq = hs[:, q:q + 1]
        for _ in range(sub_steps):
            s = s + f(s) * hq
        outs.append(s)
    return torch.stack(outs, 1)


class OdeLstm(nn.Module):
    def __init__(self, num_beams, channels, hidden, sub_steps=3, dropout=0.3):
        super().__init__()
        self.num_beams = num_beams
        self.hidden = hidden
        self.sub_steps = sub_steps
        self.extractor = Extractor(num_beams, channels)
        self.lstm = nn.LSTMCell(self.extractor.feature_size, hidden)
        self.ode = OdeFunc(hidden, hidden)
        self.dropout = nn.Dropout(dropout)
        self.head = nn.Linear(hidden, num_beams)

    def forward_queries(self, pilots, offsets):  # [B,2,P,W], [B,P,K] -> [B,P,K,W]
        b, _, p, _ = pilots.shape
        k = offsets.shape[2]
        hidden, _ = lstm_sequence(self.lstm, self.extractor(pilots))
        states = integrate_queries(self.ode, self.sub_steps, hidden.reshape(b * p, self.hidden),
                                   offsets.reshape(b * p, k))
        return self.head(self.dropout(states)).reshape(b, p, k, self.num_beams)

    def forward_last_period(self, pilots, offsets):  # [B,2,P,W], [B,K] -> [B,K,W]
        _, last = lstm_sequence(self.lstm, self.extractor(pilots))
        states = integrate_queries(self.ode, self.sub_steps, last, offsets)
        return self.head(self.dropout(states))


class LstmBaseline(nn.Module):
    def __init__(self, num_beams, channels, hidden, dropout=0.3):
        super().__init__()
        self.num_beams = num_beams
        self.extractor = Extractor(num_beams, channels)
        self.lstm = nn.LSTMCell(self.extractor.feature_size, hidden)
        self.dropout = nn.Dropout(dropout)
        self.head = nn.Linear(hidden, num_beams)

    def forward_queries(self, pilots, offsets):
        b, p, k = offsets.shape
        hidden, _ = lstm_sequence(self.lstm, self.extractor(pilots))
        logits = self.head(self.dropout(hidden))  # [B, P, W]
        return logits.unsqueeze(2).expand(b, p, k, self.num_beams)

    def forward_last_period(self, pilots, offsets):
        b, k = offsets.shape
        _, last = lstm_sequence(self.lstm, self.extractor(pilots))
        logits = self.head(self.dropout(last))  # [B, W]
        return logits.unsqueeze(1).expand(b, k, self.num_beams)


TRACKING = dict(num_beams=11, channels=[32, 64], hidden=64)
SCANNING = dict(num_beams=64, channels=[64, 256, 256], hidden=256)


# ---------------------------------------------------------------------------------------
# Benchmarks
# ---------------------------------------------------------------------------------------


def query_cross_entropy(logits, labels):
    """CE summed over periods and instants, averaged over the batch."""
    b = logits.shape[0]
    logp = F.log_softmax(logits, dim=3)
    return -logp.gather(3, labels.unsqueeze(3)).sum() / b


def host_batch(beams, b, p, k, seed):
    rng = np.random.default_rng(seed)
    pilots = rng.standard_normal((b, 2, p, beams)).astype(np.float32)
    offsets = np.sort(rng.random((b, p, k), dtype=np.float32), axis=2)
    labels = rng.integers(0, beams, size=(b, p, k), dtype=np.int64)
    return pilots, offsets, labels


def autocast(enabled):
    """torch.autocast("cpu", dtype=torch.bfloat16) when `enabled` (--autocast), else a no-op."""
    return torch.autocast("cpu", dtype=torch.bfloat16, enabled=enabled)


def train_speed(name, make, beams, steps, warmup=2, amp=False):
    torch.manual_seed(1)
    model = make()
    model.train()
    optim = torch.optim.Adam(model.parameters(), lr=1e-4)
    pilots, offsets, labels = host_batch(beams, 32, 10, 9, 2)
    times = []
    for step in range(steps + warmup):
        t0 = time.perf_counter()
        x = torch.from_numpy(pilots.copy())
        o = torch.from_numpy(offsets.copy())
        y = torch.from_numpy(labels.copy())
        with autocast(amp):
            loss = query_cross_entropy(model.forward_queries(x, o).float(), y)
        _ = loss.item()
        optim.zero_grad(set_to_none=True)
        loss.backward()
        optim.step()
        if step >= warmup:
            times.append(time.perf_counter() - t0)
    m = float(np.median(times))
    tag = "train-autocast" if amp else "train"
    print(f"{tag:<6} {name:<22} {m * 1e3:>8.1f} ms/step  {32.0 / m:>8.0f} samples/s", flush=True)


def train_split(name, make, beams, steps, warmup=2):
    """Median ms of forward+loss, backward and Adam step separately (diagnostics only)."""
    torch.manual_seed(1)
    model = make()
    model.train()
    optim = torch.optim.Adam(model.parameters(), lr=1e-4)
    pilots, offsets, labels = host_batch(beams, 32, 10, 9, 2)
    x, o, y = (torch.from_numpy(a) for a in (pilots, offsets, labels))
    fw, bw, st = [], [], []
    for step in range(steps + warmup):
        t0 = time.perf_counter()
        loss = query_cross_entropy(model.forward_queries(x, o), y)
        _ = loss.item()
        t1 = time.perf_counter()
        optim.zero_grad(set_to_none=True)
        loss.backward()
        t2 = time.perf_counter()
        optim.step()
        t3 = time.perf_counter()
        if step >= warmup:
            fw.append(t1 - t0)
            bw.append(t2 - t1)
            st.append(t3 - t2)
    med = lambda v: float(np.median(v)) * 1e3
    print(f"split  {name:<22} forward+loss {med(fw):7.1f} ms  backward {med(bw):7.1f} ms  "
          f"adam {med(st):6.1f} ms", flush=True)


def profile_ops(name, make, beams, steps=5):
    """torch.profiler table of one model's training steps (diagnostics only)."""
    from torch.profiler import ProfilerActivity, profile
    torch.manual_seed(1)
    model = make()
    model.train()
    optim = torch.optim.Adam(model.parameters(), lr=1e-4)
    pilots, offsets, labels = host_batch(beams, 32, 10, 9, 2)
    x, o, y = (torch.from_numpy(a) for a in (pilots, offsets, labels))

    def step():
        loss = query_cross_entropy(model.forward_queries(x, o), y)
        optim.zero_grad(set_to_none=True)
        loss.backward()
        optim.step()

    step(); step()
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        for _ in range(steps):
            step()
    print(f"# profile {name}, {steps} steps")
    print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=20), flush=True)


def infer_latency(name, make, beams, runs, warmup=3, amp=False):
    torch.manual_seed(1)
    model = make()
    model.eval()
    pilots, _, _ = host_batch(beams, 1, 10, 1, 3)
    pilots = pilots.reshape(-1)  # one user's window, [2, P, beams] row-major
    offsets = np.arange(1, 100, dtype=np.float32) / 100.0
    times = []
    with torch.no_grad(), autocast(amp):
        for r in range(runs + warmup):
            t0 = time.perf_counter()
            x = torch.from_numpy(pilots.copy()).reshape(1, 2, 10, beams)
            o = torch.from_numpy(offsets.copy()).reshape(1, 99)
            logits = model.forward_last_period(x, o).float()  # [1, 99, beams]
            probs = torch.softmax(logits, dim=-1).reshape(99, beams).numpy()
            best = probs.argmax(axis=1)
            assert len(best) == 99
            if r >= warmup:
                times.append(time.perf_counter() - t0)
    m = float(np.median(times))
    tag = "infer-autocast" if amp else "infer"
    print(f"{tag:<6} {name:<22} {m * 1e3:>8.3f} ms / 99 instants (median of {runs})", flush=True)


def main():
    threads = int(os.environ.get("BENCH_THREADS", "2"))
    steps = int(os.environ.get("BENCH_STEPS", "15"))
    torch.set_num_threads(threads)
    args = [a for a in sys.argv[1:] if a != "--autocast"]
    amp = "--autocast" in sys.argv[1:]
    only = args[0] if args else "all"
    print(f"# torch {torch.__version__}, threads {torch.get_num_threads()}, "
          f"python {sys.version.split()[0]}, autocast {'bf16' if amp else 'off'}", flush=True)
    cases = [
        ("ode-lstm tracking S=11", lambda: OdeLstm(**TRACKING), 11),
        ("ode-lstm scanning Q=64", lambda: OdeLstm(**SCANNING), 64),
        ("lstm tracking S=11", lambda: LstmBaseline(**TRACKING), 11),
        ("lstm scanning Q=64", lambda: LstmBaseline(**SCANNING), 64),
    ]
    if only in ("all", "train"):
        for name, make, beams in cases:
            train_speed(name, make, beams, steps, amp=amp)
    if only in ("all", "infer"):
        for name, make, beams in cases:
            infer_latency(name, make, beams, 50, amp=amp)
    if only == "split":
        for name, make, beams in cases:
            train_split(name, make, beams, steps)
    if only == "profile":
        profile_ops(cases[1][0], cases[1][1], cases[1][2])


if __name__ == "__main__":
    main()
