"""aoba's models in PyTorch: the ODE-LSTM (tracking and scanning, the paper's
and the refined designs) and the one-step LSTM baseline, in validation mode,
with the trained weights of a model folder. Copy this file next to your code.

    import aoba, aoba_torch
    model = aoba.load_model("aoba-out/models/.../track-uneven-...")
    net = aoba_torch.from_model(model)          # a torch.nn.Module, eval mode
    probs = net(torch.from_numpy(pilots), torch.from_numpy(taus))

``net(pilots, taus)`` computes what ``model(pilots, taus)`` computes (within
float32 rounding): pilots ``[C, P, beams]`` (or a batch ``[B, C, P, beams]``),
taus ``[K]`` (or ``[B, K]``) increasing fractions of the period after the last
pilot; beam probabilities ``[K, beams]`` (``[B, K, beams]``). The module tree
(and so the ``state_dict`` names) is the one ``aoba.Model.state_dict()``
documents, so ``net.load_state_dict`` takes its tensors as they are.

To train in PyTorch as aoba trains: ``net.logits(pilots, taus)`` gives the
logits ``[B, P, K, beams]`` of every period of windows ``[B, C, P, beams]``
with each period's query offsets ``[B, P, K]`` (periods are independent: each
period's ODE starts from the LSTM state after its pilot), for a cross entropy
against the best candidate beam at each query; ``net.train()`` turns on
dropout before the head and BatchNorm on batch statistics (burn keeps the
running variance of the biased batch variance, PyTorch of the unbiased one).
"""

import torch
from torch import nn

# Input channels of the physics encoding that the bump head reads
# (aoba-predict/src/spec/bump.rs).
POSITION_CHANNEL, PEAK_CHANNEL, DRIFT_CHANNEL = 2, 3, 4
# Gain of the drift channel.
DRIFT_GAIN = 8.0


class Extractor(nn.Module):
    """Input BatchNorm, ``(1, k)`` convolutions along the beam axis (each with
    BatchNorm and ReLU), then the mean over the beam axis or a flattening
    projection (Linear, ReLU): ``[N, C, beams]`` to ``[N, features]``."""

    def __init__(self, cfg):
        super().__init__()
        bn = lambda n: nn.BatchNorm2d(n, eps=cfg["bn_epsilon"], momentum=cfg["bn_momentum"])
        self.input_norm = bn(cfg["in_channels"]) if cfg["input_norm"] else None
        self.convs = nn.ModuleList()
        self.norms = nn.ModuleList()
        cin, width = cfg["in_channels"], cfg["num_beams"]
        k, s, p = cfg["kernel"], cfg["stride"], cfg["padding"]
        for cout in cfg["conv_channels"]:
            self.convs.append(nn.Conv2d(cin, cout, (1, k), stride=(1, s), padding=(0, p)))
            if cfg["conv_norm"]:
                self.norms.append(bn(cout))
            cin, width = cout, (width + 2 * p - k) // s + 1
        pooling = cfg.get("pooling", {"kind": "mean"})
        if pooling["kind"] == "flatten":
            self.project = nn.Linear(cin * width, pooling["features"])
        else:
            self.project = None

    def forward(self, x):
        x = x.unsqueeze(2)  # [N, C, 1, beams]
        if self.input_norm is not None:
            x = self.input_norm(x)
        for i, conv in enumerate(self.convs):
            x = conv(x)
            if len(self.norms):
                x = self.norms[i](x)
            x = torch.relu(x)
        x = x.squeeze(2)  # [N, channels, width]
        if self.project is None:
            return x.mean(dim=-1)
        return torch.relu(self.project(x.flatten(1)))


class OdeFunc(nn.Module):
    """The ODE's vector field ``f(s) = outer(tanh(inner(s)))``."""

    def __init__(self, hidden, width):
        super().__init__()
        self.inner = nn.Linear(hidden, width)
        self.outer = nn.Linear(width, hidden)

    def forward(self, s):
        return self.outer(torch.tanh(self.inner(s)))


class Bump(nn.Module):
    """The bump head's prior: ``-alpha * ln(1 + kappa * d^2)`` around the
    measured peak carried along at the measured drift, shifted by a learned
    displacement of the ODE state."""

    def __init__(self, hidden):
        super().__init__()
        self.shift = nn.Linear(hidden, 1)
        self.log_kappa = nn.Parameter(torch.zeros(1))
        self.log_alpha = nn.Parameter(torch.zeros(1))
        self.gamma = nn.Parameter(torch.ones(1))


def _sequence(extractor, lstm, pilots):
    """The LSTM's hidden state after each pilot, ``[B, P, hidden]``, of
    windows ``[B, C, P, beams]`` (from the zero state)."""
    b, c, p, n = pilots.shape
    feats = extractor(pilots.permute(0, 2, 1, 3).reshape(b * p, c, n)).reshape(b, p, -1)
    h = pilots.new_zeros(b, lstm.hidden_size)
    cell = pilots.new_zeros(b, lstm.hidden_size)
    states = []
    for i in range(p):
        h, cell = lstm(feats[:, i], (h, cell))
        states.append(h)
    return torch.stack(states, dim=1)


def _per_period(pilots, taus):
    """Every period of windows ``[B, C, P, beams]`` as a row, in the order of
    ``_sequence(...).reshape(B * P, -1)``: its pilot ``[B * P, C, beams]`` and
    its query offsets ``[B * P, K]`` (of ``taus`` ``[B, P, K]``)."""
    b, c, p, n = pilots.shape
    return pilots.permute(0, 2, 1, 3).reshape(b * p, c, n), taus.reshape(b * p, -1)


def _batched(pilots, taus):
    single = pilots.dim() == 3
    if single:
        pilots = pilots.unsqueeze(0)
    taus = taus.to(pilots.dtype)
    if taus.dim() == 1:
        taus = taus.expand(pilots.shape[0], -1)
    return single, pilots, taus


class OdeLstm(nn.Module):
    """The ODE-LSTM of a ``config`` (``aoba.Model.config()`` of an ``ode_lstm``)."""

    def __init__(self, config):
        super().__init__()
        e = config["extractor"]
        h, beams = config["hidden_size"], e["num_beams"]
        pooling = e.get("pooling", {"kind": "mean"})
        features = pooling["features"] if pooling["kind"] == "flatten" else (
            e["conv_channels"][-1] if e["conv_channels"] else e["in_channels"])
        self.extractor = Extractor(e)
        self.lstm = nn.LSTMCell(features, h)
        self.ode = OdeFunc(h, config["ode_hidden_size"])
        self.dropout = nn.Dropout(config["dropout"])
        self.head = nn.Linear(h, beams)
        self.skip = nn.Linear(e["in_channels"] * beams, beams) if config.get("pilot_skip") else None
        self.bump = Bump(h) if config.get("bump_head") else None
        self.anchor = nn.Parameter(torch.zeros(1)) if config.get("anchored") else None
        self.solver = config["solver"]
        self.sub_steps = config["sub_steps"]

    def step(self, s, dt):
        """One solver step of size ``dt`` (``[B, 1]``)."""
        f = self.ode
        if self.solver == "euler":
            return s + f(s) * dt
        if self.solver == "heun":
            k1 = f(s)
            k2 = f(s + k1 * dt)
            return s + (k1 + k2) * (dt * 0.5)
        if self.solver == "rk4":
            half = dt * 0.5
            k1 = f(s)
            k2 = f(s + k1 * half)
            k3 = f(s + k2 * half)
            k4 = f(s + k3 * dt)
            return s + (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (dt / 6.0)
        raise ValueError(f"solver {self.solver!r}: expected euler, heun or rk4")

    def forward(self, pilots, taus):
        single, pilots, taus = _batched(pilots, taus)
        s = _sequence(self.extractor, self.lstm, pilots)[:, -1]
        probs = torch.softmax(self.queries(s, pilots[:, :, -1, :], taus), dim=-1)
        return probs[0] if single else probs

    def logits(self, pilots, taus):
        """Logits ``[B, P, K, beams]`` of every period of windows ``pilots``
        ``[B, C, P, beams]`` at its query offsets ``taus`` ``[B, P, K]``."""
        b, _, p, n = pilots.shape
        s = _sequence(self.extractor, self.lstm, pilots).reshape(b * p, -1)
        last, t = _per_period(pilots, taus.to(pilots.dtype))
        return self.queries(s, last, t).reshape(b, p, -1, n)

    def queries(self, s, last, taus):
        """Logits ``[N, K, beams]`` at offsets ``taus`` ``[N, K]`` after a pilot
        ``last`` ``[N, C, beams]`` (the raw input) whose LSTM state is ``s``."""
        prior = self.skip(last.flatten(1)) if self.skip is not None else 0.0
        at_pilot = self.bump.shift(s) if self.bump is not None else None
        prev = torch.zeros_like(taus[:, 0:1])
        out = []
        for k in range(taus.shape[1]):
            t = taus[:, k : k + 1]  # [B, 1]
            dt = t - prev
            prev = t
            step = dt if self.sub_steps == 1 else dt / self.sub_steps
            for _ in range(self.sub_steps):
                s = self.step(s, step)
            logits = self.head(self.dropout(s)) + prior
            if self.anchor is not None:
                logits = logits * (1.0 - torch.exp(-(t * torch.exp(-self.anchor))))
            if self.bump is not None:
                b = self.bump
                velocity = last[:, DRIFT_CHANNEL, 0:1] * (b.gamma / DRIFT_GAIN)
                centre = last[:, PEAK_CHANNEL, 0:1] + t * velocity + (b.shift(s) - at_pilot)
                d = last[:, POSITION_CHANNEL, :] - centre
                logits = logits - torch.exp(b.log_alpha) * torch.log(1.0 + torch.exp(b.log_kappa) * d * d)
            out.append(logits)
        return torch.stack(out, dim=1)


class LstmBaseline(nn.Module):
    """The one-step LSTM of a ``config`` (``aoba.Model.config()`` of an
    ``lstm_baseline``): one prediction per period, held over its queries."""

    def __init__(self, config):
        super().__init__()
        e = config["extractor"]
        pooling = e.get("pooling", {"kind": "mean"})
        features = pooling["features"] if pooling["kind"] == "flatten" else (
            e["conv_channels"][-1] if e["conv_channels"] else e["in_channels"])
        self.extractor = Extractor(e)
        self.lstm = nn.LSTMCell(features, config["hidden_size"])
        self.dropout = nn.Dropout(config["dropout"])
        self.head = nn.Linear(config["hidden_size"], e["num_beams"])

    def forward(self, pilots, taus):
        single, pilots, taus = _batched(pilots, taus)
        s = _sequence(self.extractor, self.lstm, pilots)[:, -1]
        probs = torch.softmax(self.head(self.dropout(s)), dim=-1)
        probs = probs.unsqueeze(1).expand(-1, taus.shape[1], -1)
        return probs[0] if single else probs

    def logits(self, pilots, taus):
        """Logits ``[B, P, K, beams]`` of every period of windows ``pilots``
        ``[B, C, P, beams]`` (each held over its ``K`` queries, ``taus``
        ``[B, P, K]``)."""
        s = _sequence(self.extractor, self.lstm, pilots)
        return self.head(self.dropout(s)).unsqueeze(2).expand(-1, -1, taus.shape[-1], -1)


def build(kind, config):
    """The untrained network of ``kind`` (``ode_lstm`` or ``lstm_baseline``)
    and ``config``."""
    if kind == "ode_lstm":
        return OdeLstm(config)
    if kind == "lstm_baseline":
        return LstmBaseline(config)
    raise ValueError(f"model kind {kind!r}: expected ode_lstm or lstm_baseline")


def from_model(model):
    """The PyTorch network of an ``aoba.Model`` with its trained weights, in
    eval mode (float32, CPU)."""
    net = build(model.kind, model.config())
    state = {k: torch.from_numpy(v) for k, v in model.state_dict().items()}
    net.load_state_dict(state, strict=True)
    return net.eval()
