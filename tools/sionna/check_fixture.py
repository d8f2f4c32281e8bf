#!/usr/bin/env python3
"""Independent float64 check of a Sionna fixture written by make_fixture.py.

Needs only numpy (no Sionna). For every position of the fixture it

1. enumerates, by brute force, every LoS / specular path of depth <= max_depth
   in the scene TOML (exact image method over all faces: ground, the four
   walls and the roof of every box; occlusion tested against all boxes),
2. matches them to the fixture's paths by (interactions, objects) and delay,
   and reports paths the fixture misses and fixture paths not found here,
3. for matched paths compares delay, angles and the complex gain with an
   exact float64 evaluation: gain = lambda/(4 pi L) exp(-j 2 pi L/lambda)
   times the polarisation/Fresnel factor of V-pol iso antennas, using

     eta  = eps_r - j sigma/(omega eps0)              (ITU-R P.2040)
     r_TE = (cos t - sqrt(eta - sin^2 t)) / (cos t + sqrt(eta - sin^2 t))
     r_TM = (eta cos t - sqrt(eta - sin^2 t)) / (eta cos t + sqrt(...))
     field vector E (tx: theta_hat(AoD)); at each reflection with incident
     direction k, reflected k', unit normal n:
        s = k x n / |k x n|,  p = s x k,  p' = s x k'
        E' = r_TE (E.s) s + r_TM (E.p) p'
     gain factor = E_final . theta_hat(AoA)

   (this is the convention Sionna RT implements; check 3 verifies it).

Run:  python3 tools/sionna/check_fixture.py [fixture.json] [--scene o1.toml]
Exit status 1 if a path is missed/extra or an error exceeds its tolerance.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import tomllib

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
C0 = 299792458.0
EPS0 = 8.8541878128e-12
SHORT_M = 0.1


class Face:
    def __init__(self, name, axis, coord, sign, lo, hi):
        self.name, self.axis, self.c, self.sign = name, axis, coord, sign
        self.lo, self.hi = np.array(lo, float), np.array(hi, float)  # 3D bbox
        self.n = np.zeros(3)
        self.n[axis] = sign


def scene_faces(sc):
    g = sc["ground"]
    z0 = g["z"]
    faces = [Face("ground", 2, z0, +1, [g["x"][0], g["y"][0], z0],
                  [g["x"][1], g["y"][1], z0])]
    boxes = []
    for b in sc["buildings"]:
        (x0, x1), (y0, y1), h = b["x"], b["y"], b["height"]
        lo, hi = [x0, y0, z0], [x1, y1, h]
        boxes.append((np.array(lo, float), np.array(hi, float)))
        for axis, (a, bb) in enumerate([(x0, x1), (y0, y1), (z0, h)]):
            for coord, sign in ((a, -1), (bb, +1)):
                if axis == 2 and sign < 0:
                    continue                   # bottom: unreachable
                flo, fhi = list(lo), list(hi)
                flo[axis] = fhi[axis] = coord
                faces.append(Face(b["name"], axis, coord, sign, flo, fhi))
    return faces, boxes


def reflect(p, f):
    q = np.array(p, float)
    q[f.axis] = 2 * f.c - q[f.axis]
    return q


def occluded(a, b, boxes, eps=1e-9):
    d = b - a
    for lo, hi in boxes:
        t0, t1 = 0.0, 1.0
        ok = True
        for i in range(3):
            if abs(d[i]) < 1e-15:
                if not (lo[i] < a[i] < hi[i]):
                    ok = False
                    break
                continue
            ta, tb = (lo[i] - a[i]) / d[i], (hi[i] - a[i]) / d[i]
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
            if t1 - t0 <= eps:
                ok = False
                break
        if ok and t1 - t0 > eps:
            return True
    return False


def trace_sequence(tx, rx, seq, boxes):
    """Vertices [tx, q1..qn, rx] of the specular path over faces `seq`,
    or None when it does not exist or is blocked."""
    images = [np.array(tx, float)]
    for f in seq:
        if (images[-1][f.axis] - f.c) * f.sign <= 0:
            return None
        images.append(reflect(images[-1], f))
    if seq and (rx[seq[-1].axis] - seq[-1].c) * seq[-1].sign <= 0:
        return None
    pts = [np.array(rx, float)]
    target = pts[0]
    for k in range(len(seq), 0, -1):
        f, img = seq[k - 1], images[k]
        den = img[f.axis] - target[f.axis]
        if abs(den) < 1e-12:
            return None
        t = (f.c - target[f.axis]) / den
        if not (1e-9 < t < 1 - 1e-9):
            return None
        q = target + t * (img - target)
        q[f.axis] = f.c
        if np.any(q < f.lo - 1e-9) or np.any(q > f.hi + 1e-9):
            return None
        # the previous point must be in front of this face
        pts.append(q)
        target = q
    pts.append(np.array(tx, float))
    pts = pts[::-1]
    for k, f in enumerate(seq, start=1):
        if (pts[k - 1][f.axis] - f.c) * f.sign <= 0:
            return None
    for a, b in zip(pts[:-1], pts[1:]):
        if occluded(a, b, boxes):
            return None
    return pts


def enumerate_paths(tx, rx, faces, boxes, max_depth):
    """All unblocked LoS/specular paths tx -> rx of depth <= max_depth.
    Face sequences are generated breadth-first (numpy), pruned by the rule
    that each image must lie in front of the next face; the reflection
    points are then back-tracked from rx for all sequences at once, and the
    few survivors are re-traced exactly with occlusion tests."""
    ax = np.array([f.axis for f in faces])
    cc = np.array([f.c for f in faces])
    sg = np.array([f.sign for f in faces], float)
    lo = np.array([f.lo for f in faces]) - 1e-9
    hi = np.array([f.hi for f in faces]) + 1e-9
    F = len(faces)
    rx = np.array(rx, float)
    out = []
    pts = trace_sequence(tx, rx, [], boxes)
    if pts is not None:
        out.append(([], pts))
    seqs = np.zeros((1, 0), int)
    imgs = [np.array(tx, float)[None, :]]          # images per depth
    for depth in range(1, max_depth + 1):
        last = imgs[-1]
        front = (last[:, ax] - cc[None, :]) * sg[None, :] > 0       # (M, F)
        if depth > 1:
            front[np.arange(len(seqs)), seqs[:, -1]] = False
        m, f = np.nonzero(front)
        seqs = np.concatenate([seqs[m], f[:, None]], axis=1)
        imgs = [im[m] for im in imgs]
        new = imgs[-1].copy()
        new[np.arange(len(f)), ax[f]] = 2 * cc[f] - new[np.arange(len(f)), ax[f]]
        imgs.append(new)
        # back-track from rx
        ok = (rx[ax[seqs[:, -1]]] - cc[seqs[:, -1]]) * sg[seqs[:, -1]] > 0
        target = np.repeat(rx[None, :], len(seqs), axis=0)
        for k in range(depth, 0, -1):
            fk = seqs[:, k - 1]
            img = imgs[k]
            r = np.arange(len(fk))
            den = img[r, ax[fk]] - target[r, ax[fk]]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (cc[fk] - target[r, ax[fk]]) / den
                ok &= (t > 1e-9) & (t < 1 - 1e-9)
                q = target + t[:, None] * (img - target)
            ok &= np.all((q >= lo[fk]) & (q <= hi[fk]), axis=1)
            target = np.where(ok[:, None], q, target)
        for row in np.nonzero(ok)[0]:
            seq = [faces[i] for i in seqs[row]]
            pts = trace_sequence(tx, rx, seq, boxes)
            if pts is not None:
                out.append((seq, pts))
    return out


def theta_hat(d):
    d = d / np.linalg.norm(d)
    th = math.acos(max(-1.0, min(1.0, d[2])))
    ph = math.atan2(d[1], d[0])
    return np.array([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph),
                     -math.sin(th)]), math.degrees(th), math.degrees(ph)


def exact_path(pts, seq, f_hz, mats, eps0=EPS0):
    lam = C0 / f_hz
    seg = [b - a for a, b in zip(pts[:-1], pts[1:])]
    L = sum(np.linalg.norm(s) for s in seg)
    e, zen_t, az_t = theta_hat(seg[0])
    E = e.astype(complex)
    for k, f in enumerate(seq):
        ki = seg[k] / np.linalg.norm(seg[k])
        ko = seg[k + 1] / np.linalg.norm(seg[k + 1])
        eps_r, sigma = mats[f.name]
        eta = eps_r - 1j * sigma / (2 * math.pi * f_hz * eps0)
        cos_t = abs(np.dot(ki, f.n))
        root = np.sqrt(eta - (1 - cos_t ** 2))
        r_te = (cos_t - root) / (cos_t + root)
        r_tm = (eta * cos_t - root) / (eta * cos_t + root)
        s = np.cross(ki, f.n)
        if np.linalg.norm(s) < 1e-12:      # normal incidence: any s
            s = np.cross(ki, [0.0, 0.0, 1.0] if abs(ki[2]) < 0.9 else
                         [1.0, 0.0, 0.0])
        s /= np.linalg.norm(s)
        p, p2 = np.cross(s, ki), np.cross(s, ko)
        E = r_te * np.dot(E, s) * s + r_tm * np.dot(E, p) * p2
    e_r, zen_r, az_r = theta_hat(-seg[-1])
    g = lam / (4 * math.pi * L) * np.dot(E, e_r) * np.exp(-2j * math.pi * L / lam)
    return dict(delay_s=L / C0, aod_az_deg=az_t, aod_zen_deg=zen_t,
                aoa_az_deg=az_r, aoa_zen_deg=zen_r, gain=g, length=L)


def angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fixture", nargs="?", default=str(
        REPO / "crates/aoba-channel/tests/fixtures/sionna_o1_bs1.json"))
    ap.add_argument("--scene", default=str(
        REPO / "crates/aoba-channel/scenes/o1.toml"))
    ap.add_argument("--limit", type=int, default=0,
                    help="check only the first N positions")
    args = ap.parse_args()

    fx = json.loads(pathlib.Path(args.fixture).read_text())
    sc = tomllib.loads(pathlib.Path(args.scene).read_text())
    gen = fx["generator"]
    f_hz, depth, tx = gen["frequency_hz"], gen["max_depth"], gen["bs_position"]
    fg = f_hz / 1e9
    matp = {m["name"]: (m["a"] * fg ** m["b"], m["c"] * fg ** m["d"])
            for m in sc["materials"]}
    mats = {"ground": matp[sc["ground"]["material"]]}
    for b in sc["buildings"]:
        mats[b["name"]] = matp[b["material"]]
    faces, boxes = scene_faces(sc)

    positions = fx["positions"][: args.limit or None]
    missed, extra, n_ref, n_fx = [], [], 0, 0
    # mag_rel / phase_rad: relative to the exact gain itself (large near
    # the Brewster angle, where |r_TM| -> 0); vec_rel: |g - g_exact| over the
    # free-space amplitude lambda/(4 pi L) of the same path.
    err = dict(delay_m=0.0, ang_deg=0.0, mag_rel=0.0, phase_rad=0.0,
               vec_rel=0.0, delay_m_los=0.0, phase_rad_los=0.0,
               delay_m_ground=0.0)
    worst_mag = None
    # Paths with a segment shorter than SHORT_M (a reflection a few mm from
    # a wall/ground corner) are ill-conditioned for Sionna: it re-derives
    # every segment direction from float32 vertices that its ray offsets
    # (~(1+|p|) 5e-6 m) displace, so their gains are only listed.
    short = []
    phase_by_depth = {}
    ground_check = []
    los_expected = los_found = 0
    for ip, pos in enumerate(positions):
        rx = pos["position"]
        ref = enumerate_paths(tx, rx, faces, boxes, depth)
        n_ref += len(ref)
        n_fx += len(pos["paths"])
        unused = list(range(len(pos["paths"])))
        for seq, pts in ref:
            key = ("R" * len(seq) if seq else "LoS", [f.name for f in seq])
            ex = exact_path(pts, seq, f_hz, mats)
            if not seq:
                los_expected += 1
            cands = [j for j in unused
                     if (pos["paths"][j]["interactions"],
                         pos["paths"][j].get("objects", key[1])) == key]
            cands.sort(key=lambda j: abs(pos["paths"][j]["delay_s"]
                                         - ex["delay_s"]))
            if not cands or abs(pos["paths"][cands[0]]["delay_s"]
                                - ex["delay_s"]) * C0 > 0.01:
                missed.append((ip, key, ex["length"],
                               20 * math.log10(abs(ex["gain"]))))
                continue
            j = cands[0]
            unused.remove(j)
            p = pos["paths"][j]
            if not seq:
                los_found += 1
            g = p["gain_re"] + 1j * p["gain_im"]
            dm = abs(p["delay_s"] - ex["delay_s"]) * C0
            ph = abs(np.angle(g / ex["gain"]))
            err["delay_m"] = max(err["delay_m"], dm)
            min_seg = min(np.linalg.norm(b - a) for a, b in zip(pts[:-1], pts[1:]))
            if min_seg < SHORT_M:
                short.append((ip, key, min_seg, p["power_db"], g / ex["gain"]))
                continue
            mr = abs(abs(g) / abs(ex["gain"]) - 1)
            if mr > err["mag_rel"]:
                err["mag_rel"] = mr
                worst_mag = (ip, key, p["power_db"], g / ex["gain"])
            lam = C0 / f_hz
            err["vec_rel"] = max(err["vec_rel"], abs(g - ex["gain"])
                                 * 4 * math.pi * ex["length"] / lam)
            err["phase_rad"] = max(err["phase_rad"], ph)
            phase_by_depth.setdefault(len(seq), []).append(ph)
            if not seq:
                err["delay_m_los"] = max(err["delay_m_los"], dm)
                err["phase_rad_los"] = max(err["phase_rad_los"], ph)
            for a in ("aod_az_deg", "aoa_az_deg"):
                err["ang_deg"] = max(err["ang_deg"], angle_diff(p[a], ex[a]))
            for a in ("aod_zen_deg", "aoa_zen_deg"):
                err["ang_deg"] = max(err["ang_deg"], abs(p[a] - ex[a]))
            if key == ("R", ["ground"]):
                ground_check.append((pts, g, ex))
                image = np.array(tx, float)
                image[2] = 2 * sc["ground"]["z"] - image[2]
                err["delay_m_ground"] = max(
                    err["delay_m_ground"],
                    abs(p["delay_s"] * C0 - np.linalg.norm(image - rx)))
        for j in unused:
            q = pos["paths"][j]
            extra.append((ip, q["interactions"], q.get("objects"),
                          q["delay_s"] * C0, q["power_db"]))

    print(f"positions checked: {len(positions)}")
    print(f"paths: reference {n_ref}, fixture {n_fx}; "
          f"LoS expected {los_expected}, found {los_found}")
    print("max errors (fixture vs exact float64): "
          + ", ".join(f"{k}={v:.3g}" for k, v in err.items()))
    if worst_mag:
        print(f"  worst |gain| ratio: position {worst_mag[0]} {worst_mag[1]} "
              f"power {worst_mag[2]:.1f} dB, fixture/exact {worst_mag[3]:.4f}")
    for d, v in sorted(phase_by_depth.items()):
        print(f"  depth {d}: {len(v)} paths, phase error median "
              f"{np.median(v):.2g} rad, p95 {np.percentile(v, 95):.2g}, "
              f"max {max(v):.2g}")
    if ground_check:
        # Single ground bounce: which Fresnel coefficient does Sionna use?
        pts, g, ex = ground_check[0]
        L = ex["length"]
        lam = C0 / f_hz
        fs = lam / (4 * math.pi * L) * np.exp(-2j * math.pi * L / lam)
        ki = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
        cos_t = abs(ki[2])
        eps_r, sigma = mats["ground"]
        eta = eps_r - 1j * sigma / (2 * math.pi * f_hz * EPS0)
        root = np.sqrt(eta - (1 - cos_t ** 2))
        r_te = (cos_t - root) / (cos_t + root)
        r_tm = (eta * cos_t - root) / (eta * cos_t + root)
        print(f"ground bounce example: incidence {math.degrees(math.acos(cos_t)):.2f}"
              f" deg from normal, gain/free-space = {g / fs:.5f}; "
              f"r_TM = {r_tm:.5f}, r_TE = {r_te:.5f}")
    for sh in short:
        print(f"  short-segment path (not in the errors above): position "
              f"{sh[0]} {sh[1]} shortest segment {sh[2] * 100:.1f} cm, power "
              f"{sh[3]:.1f} dB, fixture/exact gain {sh[4]:.4f}")
    for m in missed:
        print("MISSED", m)
    for e in extra:
        print("EXTRA", e)
    bad = (missed or extra or err["vec_rel"] > 1e-2 or err["ang_deg"] > 0.05
           or err["delay_m"] > 1e-3)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
