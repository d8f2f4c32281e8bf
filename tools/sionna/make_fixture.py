#!/usr/bin/env python3
"""Build a Sionna RT reference fixture for aoba's image-method ray tracer.

What it does
------------
1. Reads an aoba scene TOML (default: crates/aoba-channel/scenes/o1.toml).
2. Exports it as a Mitsuba 3 XML scene for Sionna RT (``o1.xml`` plus one PLY
   mesh per object under ``tools/sionna/o1_scene/``): the ground is a
   rectangle (2 triangles, normal +z) at ``ground.z``; every building is a
   closed axis-aligned box (12 triangles, outward normals) from ``ground.z`` to
   ``height``.
3. Places one transmitter at a base station (``--bs``) and receivers at the
   positions of a CSV file (``--positions``, one ``x,y,z`` per line) or at
   ``--random N`` positions drawn with ``--seed S`` (uniform in the street:
   x in [239, 275], y in [312.8, 472.8], z = 2, i.e. rows 100..900 of user
   grid 1; positions are rounded to multiples of 1/64 m, which float32 and a
   9-digit decimal both hold exactly, and the rounded values are traced).
4. Runs Sionna RT's PathSolver: isotropic single antennas, vertical
   polarisation at both ends, carrier 28 GHz, LoS + specular reflection only
   (no refraction, no diffuse scattering, no diffraction), max_depth 3.
5. Writes every path Sionna found, per position, sorted by power, as JSON in
   the schema printed by ``aoba trace --format json``.

Install (CPU only, Debian bookworm, Python 3.11)
------------------------------------------------
    apt-get update && apt-get install -y libllvm19
    pip install sionna-rt numpy          # tested: sionna-rt 2.2.0,
                                         # mitsuba 3.9.1, drjit 1.5.0,
                                         # numpy 2.4.6
Dr.Jit finds /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 on its own; if it does
not, export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so (this
script sets that variable itself when it is unset and the file exists).

Run (from the repository root; ~1 min on 2 cores for the committed fixture)
---------------------------------------------------------------------------
    python3 tools/sionna/make_fixture.py --bs 1 --random 300 --seed 7 \
        --samples 1000000 \
        --out crates/aoba-channel/tests/fixtures/sionna_o1_bs1.json
    python3 tools/sionna/check_fixture.py     # independent float64 check

    python3 tools/sionna/make_fixture.py --positions pts.csv --out my.json
    python3 tools/sionna/make_fixture.py --random 20 --time   # timing only

Conventions of the output (checked on LoS in ``check_los``; every path
is checked by ``check_fixture.py``)
----------------------------------------------------------------------
* ``delay_s``: Sionna's ``paths.tau`` (total path length / c).
* ``gain_re/gain_im``: the complex path coefficient at the carrier,
  ``gain = a * exp(-j 2 pi f tau)`` where ``a`` is Sionna's ``paths.a``.
  Sionna's ``a`` is the *passband* coefficient: it contains the free-space
  spreading lambda/(4 pi d), the antenna patterns and polarisation
  projections, and the (complex) Fresnel coefficients of the reflections, but
  NOT the propagation phase; Sionna applies exp(-j 2 pi f tau) itself only in
  ``Paths.cir()``/``cfr()`` (baseband a_b = a exp(-j 2 pi f tau)). With the
  factor applied a LoS path is lambda/(4 pi d) exp(-j 2 pi d / lambda), which
  is aoba's convention. No conjugation is applied.
* ``power_db`` = 20 log10 |gain|.
* Angles, degrees, DeepMIMO convention = Sionna's global spherical angles:
  azimuth from +x counter-clockwise, zenith from +z (90 = horizon). AoD is the
  direction in which the path leaves the BS (Sionna ``theta_t``/``phi_t``);
  AoA is the direction from the receiver towards where the path arrives from
  (Sionna ``theta_r``/``phi_r``). Azimuths are wrapped to (-180, 180].
* Polarisation (V-pol iso antennas: the field leaves along theta_hat(AoD)
  and is received by projecting on theta_hat(AoA)); at a reflection with
  incident direction k, reflected k', normal n, Sionna applies
      s = k x n / |k x n|,  p = s x k,  p' = s x k',
      E' = r_TE (E.s) s + r_TM (E.p) p',
      r_TE = (cos t - sqrt(eta - sin^2 t)) / (cos t + sqrt(eta - sin^2 t)),
      r_TM = (eta cos t - sqrt(eta - sin^2 t)) / (eta cos t + sqrt(...)),
      eta = eps_r - j sigma / (omega eps0), t = angle from the normal,
  so r_TM -> -1 at grazing and r_TM = -r_TE at normal incidence. A single
  ground bounce thus has gain = r_TM lambda/(4 pi d_image) e^{-j k d_image}.
* ``interactions``: "LoS", or one "R" per specular reflection.
* ``objects``: names (TOML building names, or "ground") of the reflecting
  objects, in order from the BS to the receiver.

Material: the TOML material "concrete" (a=5.24, b=0, c=0.0462, d=0.7822) is
Sionna's ITU material "concrete" (ITU-R P.2040 table 3, same numbers; checked
at run time). Sionna models every surface as a slab of the material's
``thickness`` (ITU-R P.2040 eqs. 43/44): R = r (1 - e^{-j2q}) /
(1 - r^2 e^{-j2q}), q = 2 pi d/lambda sqrt(eta - sin^2 theta). We use
d = 1 m: at 28 GHz concrete's attenuation makes |e^{-j2q}| ~ 1e-46 (it
underflows to 0 in float32), so R equals the half-space Fresnel coefficient r
exactly. Refraction is switched off, so no ray goes through a wall.

Precision: Sionna RT computes in float32 (mitsuba variant
``llvm_ad_mono_polarized``). To keep float32 coordinates small, everything
handed to Sionna is shifted by ``--origin`` (default: the BS x, y, rounded to
1/64 m, and ground z), which makes reflected-path phases ~4x more precise
than tracing in raw scene coordinates (~400 m). Against an exact float64 image method (check_fixture.py) the
committed fixture has delays within 3e-5 m / c, angles within 5e-4 deg,
gain phases within 6e-3 rad (LoS, limited by float32 tau) and 2e-2 rad
(depth 3), |gain| within 1e-5 (LoS) and 1e-2 (reflections), except paths
with a segment of a few cm (a reflection a few mm from a wall-ground
corner), whose |gain| is off by up to 7%: Sionna re-derives segment
directions from vertices that its ray-offset epsilon displaces by ~0.3 mm.
Sionna's PathSolver is not bit-deterministic: reruns give the same paths with
float32-level differences.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import statistics
import sys
import time
import tomllib

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_SCENE = REPO / "crates/aoba-channel/scenes/o1.toml"
DEFAULT_XML_DIR = REPO / "tools/sionna/o1_scene"
DEFAULT_OUT = REPO / "crates/aoba-channel/tests/fixtures/sionna_o1_bs1.json"

C0 = 299792458.0                 # speed of light used by Sionna [m/s]
FREQUENCY_HZ = 28e9
SLAB_THICKNESS_M = 1.0           # see module docstring
# Random receivers: rows 100..900 of user grid 1 (y = 293 + (r-1)*0.2).
RANDOM_X = (239.0, 275.0)
RANDOM_Y = (312.8, 472.8)
RANDOM_Z = 2.0

_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = _LLVM


# --------------------------------------------------------------------------
# Scene export
# --------------------------------------------------------------------------

def box_mesh(x, y, z0, z1):
    """Closed axis-aligned box: 8 vertices, 12 triangles, outward normals."""
    (x0, x1), (y0, y1) = x, y
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    # Counter-clockwise seen from outside -> right-hand normal points out.
    quads = [(0, 3, 2, 1),   # bottom (-z)
             (4, 5, 6, 7),   # top (+z)
             (0, 1, 5, 4),   # y = y0 (-y)
             (2, 3, 7, 6),   # y = y1 (+y)
             (1, 2, 6, 5),   # x = x1 (+x)
             (3, 0, 4, 7)]   # x = x0 (-x)
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, f


def rect_mesh(x, y, z):
    """Horizontal rectangle at height z, normal +z."""
    (x0, x1), (y0, y1) = x, y
    v = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
    return v, [(0, 1, 2), (0, 2, 3)]


def write_ply(path, verts, faces):
    """ASCII PLY (Mitsuba reads it; easy to inspect)."""
    with open(path, "w") as fh:
        fh.write("ply\nformat ascii 1.0\n")
        fh.write(f"element vertex {len(verts)}\n")
        fh.write("property float x\nproperty float y\nproperty float z\n")
        fh.write(f"element face {len(faces)}\n")
        fh.write("property list uchar int vertex_indices\nend_header\n")
        for p in verts:
            fh.write("%.9g %.9g %.9g\n" % tuple(p))
        for t in faces:
            fh.write("3 %d %d %d\n" % t)


def check_materials(scene_toml):
    """Map every TOML material to a Sionna ITU material of the same numbers."""
    from sionna.rt.radio_materials.itu import ITU_MATERIALS_PROPERTIES
    f_ghz = FREQUENCY_HZ / 1e9
    for m in scene_toml["materials"]:
        table = ITU_MATERIALS_PROPERTIES.get(m["name"])
        if table is None:
            sys.exit(f"material {m['name']!r} is not a Sionna ITU material")
        params = [p for (lo, hi), p in table.items() if lo <= f_ghz <= hi]
        want = (m["a"], m["b"], m["c"], m["d"])
        if not params or any(abs(u - w) > 1e-9 for u, w in zip(params[0], want)):
            sys.exit(f"material {m['name']!r}: TOML {want} != Sionna ITU {params}")


def export_xml(scene_toml, out_dir, origin=(0.0, 0.0, 0.0)):
    """Write <out_dir>/<name>.xml and <out_dir>/meshes/*.ply; return xml path.

    Mesh coordinates are TOML coordinates minus `origin` (see --origin)."""
    out_dir = pathlib.Path(out_dir)
    (out_dir / "meshes").mkdir(parents=True, exist_ok=True)
    g = scene_toml["ground"]
    o = np.asarray(origin, float)
    lines = ['<scene version="2.1.0">',
             f'<!-- Generated by tools/sionna/make_fixture.py from scene '
             f'"{scene_toml["name"]}". Units: metres. Mesh coordinates = '
             f'scene TOML coordinates minus origin ({o[0]:g}, {o[1]:g}, '
             f'{o[2]:g}), a shift that keeps float32 coordinates small. -->']
    for m in scene_toml["materials"]:
        lines += [f'  <bsdf type="itu-radio-material" id="mat-{m["name"]}">',
                  f'    <string name="type" value="{m["name"]}"/>',
                  f'    <float name="thickness" value="{SLAB_THICKNESS_M}"/>',
                  '  </bsdf>']
    objects = [("ground", rect_mesh(g["x"], g["y"], g["z"]), g["material"])]
    for b in scene_toml["buildings"]:
        objects.append((b["name"],
                        box_mesh(b["x"], b["y"], g["z"], b["height"]),
                        b["material"]))
    for name, (v, f), mat in objects:
        write_ply(out_dir / "meshes" / f"{name}.ply", np.subtract(v, o), f)
        lines += [f'  <shape type="ply" id="mesh-{name}">',
                  f'    <string name="filename" value="meshes/{name}.ply"/>',
                  '    <boolean name="face_normals" value="true"/>',
                  f'    <ref id="mat-{mat}" name="bsdf"/>',
                  '  </shape>']
    lines.append("</scene>")
    xml = out_dir / f"{scene_toml['name']}.xml"
    xml.write_text("\n".join(lines) + "\n")
    return xml


# --------------------------------------------------------------------------
# Positions
# --------------------------------------------------------------------------

def random_positions(n, seed):
    """x ~ U[239,275], y ~ U[312.8,472.8] (numpy default_rng(seed), x column
    then y column of one (n, 2) uniform draw), z = 2; rounded to multiples
    of 1/64 m so that Sionna's float32 holds them exactly (a position given
    to 1 mm would already be off by up to 1.5e-5 m = 9e-3 rad at 28 GHz)."""
    rng = np.random.default_rng(seed)
    u = rng.random((n, 2))
    x = RANDOM_X[0] + (RANDOM_X[1] - RANDOM_X[0]) * u[:, 0]
    y = RANDOM_Y[0] + (RANDOM_Y[1] - RANDOM_Y[0]) * u[:, 1]
    p = np.stack([x, y, np.full(n, RANDOM_Z)], axis=1)
    q = np.round(p * 64.0) / 64.0
    for col, (lo, hi) in ((0, RANDOM_X), (1, RANDOM_Y)):   # stay inside
        q[q[:, col] < lo, col] += 1 / 64
        q[q[:, col] > hi, col] -= 1 / 64
    return q


def read_positions(path):
    pts = []
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        try:
            pts.append([float(s) for s in line.split(",")[:3]])
        except ValueError:          # header line
            continue
    return np.array(pts, dtype=float)


# --------------------------------------------------------------------------
# Tracing
# --------------------------------------------------------------------------

def load_sionna_scene(xml):
    import mitsuba as mi
    mi.set_variant("llvm_ad_mono_polarized")
    from sionna.rt import load_scene, PlanarArray
    # merge_shapes=False keeps one Sionna object per building -> object ids.
    scene = load_scene(str(xml), merge_shapes=False)
    scene.frequency = FREQUENCY_HZ
    scene.tx_array = PlanarArray(num_rows=1, num_cols=1, pattern="iso",
                                 polarization="V")
    scene.rx_array = PlanarArray(num_rows=1, num_cols=1, pattern="iso",
                                 polarization="V")
    return scene


class Tracer:
    """One transmitter at `bs_position` (TOML coordinates); receivers are
    set per solve() call. All positions handed to Sionna are shifted by
    -origin, the shift the exported meshes carry."""

    def __init__(self, scene, bs_position, max_depth, samples_per_src,
                 origin=(0.0, 0.0, 0.0), seed=42):
        import mitsuba as mi
        from sionna.rt import PathSolver, Transmitter
        self.scene = scene
        self.max_depth = max_depth
        self.samples = samples_per_src
        self.seed = seed
        self.origin = np.asarray(origin, float)
        self.solver = PathSolver()
        tx = np.subtract(bs_position, self.origin)
        scene.add(Transmitter(name="tx", position=mi.Point3f(*map(float, tx))))
        self.id_to_name = {int(o.object_id): name
                           for name, o in scene.objects.items()}
        self._rx = []

    def _set_receivers(self, positions):
        import mitsuba as mi
        from sionna.rt import Receiver
        for name in self._rx:
            self.scene.remove(name)
        self._rx = []
        for i, p in enumerate(np.subtract(positions, self.origin)):
            name = f"rx{i}"
            self.scene.add(Receiver(name=name,
                                    position=mi.Point3f(*map(float, p))))
            self._rx.append(name)

    def solve(self, positions):
        """Trace all positions in one PathSolver call; return raw Paths."""
        self._set_receivers(positions)
        return self.solver(self.scene, max_depth=self.max_depth,
                           samples_per_src=self.samples,
                           max_num_paths_per_src=10**7,
                           synthetic_array=True, los=True,
                           specular_reflection=True, diffuse_reflection=False,
                           refraction=False, diffraction=False,
                           edge_diffraction=False, seed=self.seed)

    def extract(self, paths, positions):
        """Paths -> list of per-position dicts (aoba JSON schema)."""
        from sionna.rt.constants import InteractionType
        a_re, a_im = (np.array(t) for t in paths.a)
        n_rx = len(positions)
        # a: [rx, rx_ant, tx, tx_ant, paths]; the rest: [rx, tx, paths]
        a = (a_re + 1j * a_im).reshape(n_rx, -1)
        tau = np.array(paths.tau).reshape(n_rx, -1)
        th_t = np.array(paths.theta_t).reshape(n_rx, -1)
        ph_t = np.array(paths.phi_t).reshape(n_rx, -1)
        th_r = np.array(paths.theta_r).reshape(n_rx, -1)
        ph_r = np.array(paths.phi_r).reshape(n_rx, -1)
        valid = np.array(paths.valid).reshape(n_rx, -1)
        inter = np.array(paths.interactions).reshape(-1, n_rx, tau.shape[1])
        objs = np.array(paths.objects).reshape(-1, n_rx, tau.shape[1])
        if a.shape[1] != tau.shape[1]:
            raise RuntimeError("unexpected Paths tensor shapes")
        k = 2 * np.pi * FREQUENCY_HZ
        out = []
        for i, pos in enumerate(positions):
            plist = []
            for j in np.nonzero(valid[i])[0]:
                types = [int(t) for t in inter[:, i, j]
                         if t != InteractionType.NONE]
                if any(t != InteractionType.SPECULAR for t in types):
                    raise RuntimeError(f"non-specular interaction {types}")
                g = a[i, j] * np.exp(-1j * k * float(tau[i, j]))
                names = [self.id_to_name.get(int(o), f"?{int(o)}")
                         for o, t in zip(objs[:, i, j], inter[:, i, j])
                         if t != InteractionType.NONE]
                plist.append({
                    "interactions": "R" * len(types) if types else "LoS",
                    "delay_s": float(tau[i, j]),
                    "aod_az_deg": wrap180(math.degrees(ph_t[i, j])),
                    "aod_zen_deg": math.degrees(th_t[i, j]),
                    "aoa_az_deg": wrap180(math.degrees(ph_r[i, j])),
                    "aoa_zen_deg": math.degrees(th_r[i, j]),
                    "gain_re": float(g.real),
                    "gain_im": float(g.imag),
                    "power_db": 20 * math.log10(max(abs(g), 1e-300)),
                    "objects": names,
                })
            plist.sort(key=lambda p: -p["power_db"])
            out.append({"position": [float(v) for v in pos], "paths": plist})
        return out


def wrap180(deg):
    deg = math.fmod(deg, 360.0)
    if deg <= -180.0:
        deg += 360.0
    elif deg > 180.0:
        deg -= 360.0
    return deg


def round_sig(x, sig=9):
    if isinstance(x, float):
        if x == 0.0 or not math.isfinite(x):
            return x
        return float(f"{x:.{sig}g}")
    if isinstance(x, list):
        return [round_sig(v, sig) for v in x]
    if isinstance(x, dict):
        return {k: round_sig(v, sig) for k, v in x.items()}
    return x


def check_los(results, bs_position):
    """Check the documented conventions on every LoS path found; return the
    worst relative magnitude error and the worst phase error [rad] of the
    LoS gains against lambda/(4 pi d) exp(-j 2 pi d/lambda)."""
    lam = C0 / FREQUENCY_HZ
    worst_mag = worst_phase = 0.0
    for r in results:
        for p in r["paths"]:
            if p["interactions"] != "LoS":
                continue
            d_vec = np.subtract(r["position"], bs_position)
            d = float(np.linalg.norm(d_vec))
            want = lam / (4 * np.pi * d) * np.exp(-2j * np.pi * d / lam)
            got = p["gain_re"] + 1j * p["gain_im"]
            worst_mag = max(worst_mag, abs(abs(got) / abs(want) - 1))
            worst_phase = max(worst_phase, abs(np.angle(got / want)))
            az = math.degrees(math.atan2(d_vec[1], d_vec[0]))
            zen = math.degrees(math.acos(d_vec[2] / d))
            assert abs(p["delay_s"] * C0 - d) < 1e-4, p
            assert abs(wrap180(p["aod_az_deg"] - az)) < 0.01, p
            assert abs(p["aod_zen_deg"] - zen) < 0.01, p
            assert abs(wrap180(p["aoa_az_deg"] - az - 180)) < 0.01, p
            assert abs(p["aoa_zen_deg"] - (180 - zen)) < 0.01, p
    # float32: |gain| is good to ~1e-6, the phase to a few 1e-3 rad.
    assert worst_mag < 1e-5, f"LoS |gain| off by {worst_mag}"
    assert worst_phase < 2e-2, f"LoS gain phase off by {worst_phase} rad"
    return worst_mag, worst_phase


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default=str(DEFAULT_SCENE))
    ap.add_argument("--xml-dir", default=str(DEFAULT_XML_DIR))
    ap.add_argument("--bs", type=int, default=1)
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--positions", help="CSV file, x,y,z per line")
    src.add_argument("--random", type=int, metavar="N")
    ap.add_argument("--seed", type=int, default=7,
                    help="seed of the --random positions")
    ap.add_argument("--max-depth", type=int, default=3)
    ap.add_argument("--samples", type=int, default=10**6,
                    help="samples_per_src (rays shot from the BS)")
    ap.add_argument("--batch", type=int, default=100,
                    help="receivers per PathSolver call")
    ap.add_argument("--origin", default="bs",
                    help="'x,y,z' subtracted from all coordinates handed to "
                         "Sionna (float32), or 'bs' (default): the BS x, y "
                         "rounded to 1/64 m, and the ground z")
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    ap.add_argument("--time", action="store_true",
                    help="only measure the time per position, write nothing")
    ap.add_argument("--time-runs", type=int, default=3)
    args = ap.parse_args()

    scene_toml = tomllib.loads(pathlib.Path(args.scene).read_text())
    bs = {b["id"]: b["position"] for b in scene_toml["base_stations"]}
    if args.bs not in bs:
        sys.exit(f"no base station {args.bs} in {args.scene}")
    bs_pos = [float(v) for v in bs[args.bs]]
    if args.positions:
        positions = read_positions(args.positions)
    else:
        positions = random_positions(args.random or 300, args.seed)

    import sionna.rt
    import mitsuba as mi
    import drjit as dr
    check_materials(scene_toml)
    if args.origin == "bs":
        origin = [round(bs_pos[0] * 64) / 64, round(bs_pos[1] * 64) / 64,
                  float(scene_toml["ground"]["z"])]
    else:
        origin = [float(v) for v in args.origin.split(",")]
    xml = export_xml(scene_toml, args.xml_dir, origin)
    scene = load_sionna_scene(xml)
    tracer = Tracer(scene, bs_pos, args.max_depth, args.samples, origin)

    if args.time:
        time_per_position(tracer, positions, args)
        return

    results = []
    t0 = time.perf_counter()
    for s in range(0, len(positions), args.batch):
        chunk = positions[s:s + args.batch]
        results += tracer.extract(tracer.solve(chunk), chunk)
        print(f"  traced {len(results)}/{len(positions)} positions "
              f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr)
    worst_mag, worst_phase = check_los(results, bs_pos)

    n_paths = [len(r["paths"]) for r in results]
    notes = (
        f"Scene {scene_toml['name']} from {os.path.relpath(args.scene, REPO)} "
        f"exported to Mitsuba XML (PLY boxes + ground rectangle), ITU concrete "
        f"(eps_r=5.24, sigma=0.0462 f_GHz^0.7822) as a {SLAB_THICKNESS_M} m "
        f"slab (= half-space Fresnel at 28 GHz). Iso antennas, V-pol both "
        f"ends, LoS + specular reflections only (no refraction, diffuse, "
        f"diffraction), mitsuba {mi.__version__} llvm_ad_mono_polarized "
        f"(float32), drjit {dr.__version__}. gain = Sionna a * exp(-j 2 pi f "
        f"tau) (LoS checked against lambda/(4 pi d) exp(-j 2 pi d/lambda): "
        f"max |gain| rel. error {worst_mag:.1e}, max phase error "
        f"{worst_phase:.1e} rad). Angles: DeepMIMO convention (az from "
        f"+x CCW, zenith from +z); AoA points from the receiver towards the "
        f"arriving path. Reflection (V-pol: field theta_hat(AoD) out, "
        f"projected on theta_hat(AoA)): E' = r_TE (E.s) s + r_TM (E.p) p', "
        f"s = k x n/|k x n|, p = s x k, p' = s x k', r_TM = (eta cos t - "
        f"sqrt(eta - sin^2 t))/(eta cos t + sqrt(..)), r_TE = (cos t - sqrt(..))"
        f"/(cos t + sqrt(..)); a single ground bounce is r_TM times free "
        f"space. objects: reflecting objects BS->UE. Sionna ran in "
        f"coordinates shifted by -origin {origin} (float32 precision); all "
        f"positions here are scene coordinates. Positions: "
        + (f"--random {len(positions)} --seed {args.seed} (x U[239,275], "
           f"y U[312.8,472.8], z 2, rounded to 1/64 m)" if not args.positions
           else f"from {args.positions}")
        + f". Sionna PathSolver seed 42, {args.batch} receivers per call.")
    doc = {
        "generator": {
            "tool": "sionna-rt",
            "version": sionna.rt.__version__,
            "max_depth": args.max_depth,
            "samples_per_src": args.samples,
            "frequency_hz": FREQUENCY_HZ,
            "bs": args.bs,
            "bs_position": bs_pos,
            "notes": notes,
        },
        "positions": round_sig(results),
    }
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"wrote {out}: {len(results)} positions, "
          f"{sum(n_paths)} paths ({np.mean(n_paths):.2f}/position, "
          f"min {min(n_paths)}, max {max(n_paths)}), "
          f"{out.stat().st_size / 1024:.0f} KiB", file=sys.stderr)


def time_per_position(tracer, positions, args):
    """Median wall time of PathSolver calls, after a warm-up call, divided
    by the number of receivers per call; for 1 receiver and for --batch."""
    import drjit as dr

    def run(chunk):
        t0, c0 = time.perf_counter(), time.process_time()
        p = tracer.solve(chunk)
        dr.eval(p.a, p.tau, p.theta_t, p.phi_t, p.theta_r, p.phi_r)
        np.array(p.a[0])
        return time.perf_counter() - t0, time.process_time() - c0

    for n in sorted({1, min(args.batch, len(positions))}):
        chunk = positions[:n]
        run(chunk)                                    # warm-up / JIT
        runs = [run(chunk) for _ in range(args.time_runs)]
        med = statistics.median(t for t, _ in runs)
        cpu = statistics.median(c for _, c in runs)
        print(f"samples_per_src={args.samples} max_depth={args.max_depth} "
              f"receivers/call={n}: median wall {med:.3f} s/call "
              f"= {med / n * 1e3:.1f} ms/position, median CPU "
              f"{cpu / n * 1e3:.1f} ms/position "
              f"(wall runs: {', '.join(f'{t:.3f}' for t, _ in runs)}; "
              f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} "
              f"CPUs)")


if __name__ == "__main__":
    main()
