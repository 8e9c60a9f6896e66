"""The comparison harness: pdac's emitted code against Pinocchio and MuJoCo.

Driven by run.sh, which builds the programs first; run with the venv's python:

    harness.py prepare   # states, MuJoCo URDF copies, Pinocchio model dumps
    harness.py check     # all programs on the same states; refuses to go on if they disagree
    harness.py time      # interleaved rounds, pinned to one core; table to stdout and a file
    harness.py write-doc # the table into docs/BENCHMARKS.md (its own section, at the end)

Everything goes to bench/compare/build/ (git-ignored).
"""
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
BUILD = os.path.join(HERE, "build")
BIN = os.path.join(BUILD, "bin")
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(BUILD, "target"))
TIMER = os.environ.get("PDAC_TIMER", os.path.join(TARGET, "native", "release", "pdac-compare-timer"))
DOC = os.path.join(ROOT, "docs", "BENCHMARKS.md")
SECTION = "## Comparison with Pinocchio and MuJoCo"
COMMAND = os.environ.get("PDAC_COMPARE_COMMAND", "bench/compare/run.sh")

NSTATES = 32
SEED = 2026
# Timing: ROUNDS rounds; in each, every program runs once per robot (in a rotated order),
# warms up, calibrates, then BATCHES batches of about BATCH_MS each, its functions interleaved.
ROUNDS = int(os.environ.get("ROUNDS", "10"))
BATCHES = int(os.environ.get("BATCHES", "10"))
BATCH_MS = float(os.environ.get("BATCH_MS", "2"))
CORE = os.environ.get("CORE", "1")
TOL = 1e-9

LABELS = {
    "paper3link": "paper 3-link (robots/gorilla2/sagittal.urdf)",
    "rabbit5": "5-link planar biped (robots/rabbit/rabbit.urdf)",
    "chain6": "spatial chain, 6 joints",
    "chain12": "spatial chain, 12 joints",
    "chain24": "spatial chain, 24 joints",
}
FUNCS = ["M", "G", "C", "NLE", "MGC", "FD"]
FUNC_LABEL = {
    "M": "M(q)",
    "G": "G(q)",
    "C": "C(q,q̇)q̇",
    "NLE": "C(q,q̇)q̇ + G(q)",
    "MGC": "M + G + C(q,q̇)q̇",
    "FD": "forward dynamics q̈",
}


def manifest():
    rows = []
    with open(os.path.join(BUILD, "manifest.tsv")) as f:
        for line in f:
            name, dof, joints, ms, ops = line.rstrip("\n").split("\t")
            rows.append(
                {
                    "name": name,
                    "dof": int(dof),
                    "joints": joints.split(","),
                    "emit_ms": float(ms),
                    "ops": ops.split(";"),
                }
            )
    return rows


def robots():
    return [r for r in manifest() if not r["name"].endswith(("_folded", "_angles"))]


def paths(name):
    return {
        "urdf": os.path.join(BUILD, "urdf", name + ".urdf"),
        "mj_urdf": os.path.join(BUILD, "urdf", name + ".mujoco.urdf"),
        "pin_dump": os.path.join(BUILD, "pin", name + ".model"),
        "states": os.path.join(BUILD, "states", name + ".txt"),
    }


def programs(name):
    """(label, argv prefix before the mode, model argument) for each timer."""
    p = paths(name)
    return [
        ("pdac", [TIMER], name),
        ("pdac_pre", [TIMER], name + "_pre"),
        ("pdac_folded", [TIMER], name + "_folded"),
        ("pdac_angles", [TIMER], name + "_angles"),
        ("pin_native", [os.path.join(BIN, "pin_native")], p["pin_dump"]),
        ("pin_lib", [os.path.join(BIN, "pin_lib")], p["urdf"]),
        ("mujoco", [os.path.join(BIN, "mj_bench")], p["mj_urdf"]),
    ]


def prepare():
    import pinocchio as pin

    for sub in ["pin", "states", "check", "times"]:
        os.makedirs(os.path.join(BUILD, sub), exist_ok=True)
    rng = np.random.default_rng(SEED)
    for r in robots():
        name, p = r["name"], paths(r["name"])
        text = open(p["urdf"]).read()
        block = (
            '<mujoco><compiler discardvisual="true" fusestatic="false" '
            'balanceinertia="false" angle="radian"/></mujoco>'
        )
        text = re.sub(r"(<robot[^>]*>)", lambda m: m.group(1) + "\n  " + block, text, count=1)
        # MuJoCo refuses a zero principal moment (the 5-link biped's thin rods, izz = 0). No joint
        # of those robots turns about that axis, so a tiny moment changes none of M, G, C: the
        # agreement check below confirms it.
        text = re.sub(r'\b(ixx|iyy|izz)="0(\.0*)?"', r'\1="1e-9"', text)
        open(p["mj_urdf"], "w").write(text)

        model = pin.buildModelFromUrdf(p["urdf"])
        names = [model.names[i] for i in range(1, model.njoints)]
        if names != r["joints"]:
            print(f"{name}: Pinocchio's joint order {names} differs from ours {r['joints']}; "
                  "mapped by name")
        with open(p["pin_dump"], "w") as f:
            for i in range(1, model.njoints):
                jm = model.joints[i]
                short = jm.shortname()
                ax = jm.extract().axis if "Unaligned" in short else np.zeros(3)
                pl = model.jointPlacements[i]
                I = model.inertias[i]
                Im = I.inertia
                vals = (
                    list(ax)
                    + list(pl.rotation.reshape(-1))
                    + list(pl.translation)
                    + [I.mass]
                    + list(I.lever)
                    + [Im[0, 0], Im[0, 1], Im[0, 2], Im[1, 1], Im[1, 2], Im[2, 2]]
                )
                f.write(f"{model.names[i]} {model.parents[i]} {short} "
                        + " ".join(repr(float(x)) for x in vals) + "\n")
        n = r["dof"]
        with open(p["states"], "w") as f:
            f.write(f"{n} {NSTATES}\n{' '.join(r['joints'])}\n")
            for _ in range(NSTATES):
                q = rng.uniform(-np.pi, np.pi, n)
                v = rng.uniform(-2.0, 2.0, n)
                tau = rng.uniform(-5.0, 5.0, n)
                f.write(" ".join(repr(float(x)) for x in np.concatenate([q, v, tau])) + "\n")
    print("prepared", ", ".join(r["name"] for r in robots()))


def read_check(path):
    out = {"M": [], "g": [], "nle": [], "qdd": []}
    with open(path) as f:
        for line in f:
            tag, *xs = line.split()
            out[tag].append(np.array([float(x) for x in xs]))
    return {k: np.array(v) for k, v in out.items()}


def check():
    """Every program's M, g, nle, qdd on every state against Pinocchio (header-only build)."""
    ok = True
    report = []
    for r in robots():
        name, p = r["name"], paths(r["name"])
        res = {}
        for label, argv, model in programs(name):
            out = os.path.join(BUILD, "check", f"{name}.{label}.txt")
            subprocess.run(argv + ["check", model, p["states"], out], check=True)
            res[label] = read_check(out)
        ref = res["pin_native"]
        worst = {}
        for label, v in res.items():
            for k in ["M", "g", "nle", "qdd"]:
                scale = max(1.0, float(np.max(np.abs(ref[k]))))
                err = float(np.max(np.abs(v[k] - ref[k]))) / scale
                worst[(label, k)] = err
                if not err <= TOL:
                    ok = False
        line = f"{name}: max |x - pinocchio| / max(1, max |pinocchio|) over {NSTATES} states: " + ", ".join(
            f"{label} {max(worst[(label, k)] for k in ['M', 'g', 'nle', 'qdd']):.1e}"
            for label in res if label != "pin_native"
        )
        print(line, flush=True)
        report.append(line)
    with open(os.path.join(BUILD, "check.txt"), "w") as f:
        f.write("\n".join(report) + "\n")
    if not ok:
        print(f"DISAGREEMENT above {TOL}: not timing anything", file=sys.stderr)
        sys.exit(1)
    print(f"all programs agree to {TOL} (M, g = +dV/dq, nle = C(q,v)v + g, aba's qdd)")


def load_average():
    return open("/proc/loadavg").read().split()[:3]


def time_all():
    samples = {}  # (robot, program, func) -> [ns]
    rs = robots()
    start = (datetime.datetime.now(datetime.timezone.utc), load_average())
    for rnd in range(ROUNDS):
        for r in rs:
            progs = programs(r["name"])
            k = (rnd + rs.index(r)) % len(progs)
            progs = progs[k:] + progs[:k]
            for label, argv, model in progs:
                cmd = ["taskset", "-c", CORE] + argv + [
                    "time", model, paths(r["name"])["states"], str(BATCHES), str(BATCH_MS)]
                out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
                for line in out.splitlines():
                    f, ns = line.split()
                    samples.setdefault((r["name"], label, f), []).append(float(ns))
        print(f"round {rnd + 1}/{ROUNDS} done", flush=True)
    with open(os.path.join(BUILD, "times", "samples.tsv"), "w") as f:
        for (robot, label, func), xs in samples.items():
            f.write(f"{robot}\t{label}\t{func}\t" + " ".join(f"{x:.3f}" for x in xs) + "\n")
    end = (datetime.datetime.now(datetime.timezone.utc), load_average())
    with open(os.path.join(BUILD, "times", "run.txt"), "w") as f:
        f.write(f"{start[0].isoformat(timespec='seconds')} {' '.join(start[1])}\n")
        f.write(f"{end[0].isoformat(timespec='seconds')} {' '.join(end[1])}\n")
    text = table(samples)
    open(os.path.join(BUILD, "table.md"), "w").write(text + "\n")
    print(text)
    print(targets(samples))


def compile_times():
    """CPU time (user + sys) of rustc compiling each emitted module alone, as the timer's profile
    does (-C opt-level=3 -C codegen-units=1 -C target-cpu=native), against the timer's
    pdac_runtime."""
    import glob
    import resource
    import time

    deps = os.path.join(os.path.dirname(TIMER), "deps")
    rlib = max(glob.glob(os.path.join(deps, "libpdac_runtime-*.rlib")), key=os.path.getmtime)
    work = os.path.join(BUILD, "compile")
    os.makedirs(work, exist_ok=True)
    lines = []
    for r in manifest():
        name = r["name"]
        src = os.path.join(work, name + "_lib.rs")
        with open(src, "w") as f:
            f.write("#![allow(dead_code, unused_parens, unused_variables, clippy::all)]\n")
            f.write(f'include!("{os.path.join(BUILD, "emitted", name + ".rs")}");\n')
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        subprocess.run(["nice", "-n", "10", "rustc", "--edition", "2024", "--crate-type", "rlib",
                        "-C", "opt-level=3", "-C", "codegen-units=1", "-C", "target-cpu=native",
                        "--extern", f"pdac_runtime={rlib}", "-L", deps, src,
                        "-o", os.path.join(work, f"lib{name}.rlib")], check=True)
        wall = time.monotonic() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        lines.append(f"{name}\t{cpu:.2f}\t{wall:.2f}")
        print(f"{name}: rustc {cpu:.2f} s CPU, {wall:.2f} s wall", flush=True)
    with open(os.path.join(BUILD, "compile.tsv"), "w") as f:
        f.write("\n".join(lines) + "\n")


def load_samples():
    samples = {}
    with open(os.path.join(BUILD, "times", "samples.tsv")) as f:
        for line in f:
            robot, label, func, xs = line.rstrip("\n").split("\t")
            samples[(robot, label, func)] = [float(x) for x in xs.split()]
    return samples


def fmt(ns):
    if ns is None:
        return "—"
    if ns >= 10000:
        return f"{ns / 1000:.1f} µs"
    if ns >= 1000:
        return f"{ns / 1000:.2f} µs"
    return f"{ns:.1f} ns" if ns < 100 else f"{ns:.0f} ns"


def precomputed():
    """The named models that have a `Robot::precompute` (pdac-compare-gen's list)."""
    path = os.path.join(BUILD, "precomputed.txt")
    return set(open(path).read().split()) if os.path.exists(path) else set()


def table(samples):
    med = {k: statistics.median(v) for k, v in samples.items()}
    lines = [
        "| robot | what | pdac (named) | pdac (named, precomputed) | pdac (named, angles folded) | pdac (folded) | Pinocchio (headers, -march=native) | Pinocchio (wheel's library) | MuJoCo | Pinocchio / pdac precomputed | MuJoCo / pdac precomputed | Pinocchio / pdac folded | MuJoCo / pdac folded |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in robots():
        name = r["name"]
        for f in FUNCS:
            get = lambda lab: med.get((name, lab, f))
            pre, fold = get("pdac_pre"), get("pdac_folded")
            pins = [x for x in (get("pin_native"), get("pin_lib")) if x is not None]
            best_pin = min(pins) if pins else None
            mj = get("mujoco")
            ratio = lambda x, o: f"{x / o:.1f}×" if (x is not None and o) else "—"
            lines.append(
                f"| {name} | {FUNC_LABEL[f]} | {fmt(get('pdac'))} | {fmt(pre)} | "
                f"{fmt(get('pdac_angles'))} | {fmt(fold)} | "
                f"{fmt(get('pin_native'))} | {fmt(get('pin_lib'))} | {fmt(mj)} | "
                f"{ratio(best_pin, pre)} | {ratio(mj, pre)} | {ratio(best_pin, fold)} | {ratio(mj, fold)} |"
            )
    return "\n".join(lines)


VARIANTS = [
    ("pdac", "named parameters"),
    ("pdac_pre", "named, precomputed"),
    ("pdac_angles", "angles folded"),
    ("pdac_folded", "folded"),
]


def targets(samples):
    med = {k: statistics.median(v) for k, v in samples.items()}

    def pin(name):
        return min(med[(name, "pin_native", "MGC")], med[(name, "pin_lib", "MGC")])

    out = []
    cells = []
    for lab, what in VARIANTS:
        if ("paper3link", lab, "MGC") in med:
            r = pin("paper3link") / med[("paper3link", lab, "MGC")]
            cells.append(f"{what}: {r:.1f}× ({'met' if r >= 10 else 'missed'})")
    out.append("- paper 3-link, M + G + C(q,q̇)q̇ in one call (`dynamics`) ≥ 10× faster than "
               "Pinocchio `crba` + `nonLinearEffects`: " + "; ".join(cells))
    for n in ["chain6", "chain12", "chain24"]:
        if (n, "pdac", "MGC") not in med:
            continue
        cells = []
        for lab, what in VARIANTS:
            if (n, lab, "MGC") not in med:
                continue
            rp = pin(n) / med[(n, lab, "MGC")]
            rm = med[(n, "mujoco", "MGC")] / med[(n, lab, "MGC")]
            cells.append(f"{what}: {rp:.2f}× Pinocchio ({'met' if rp >= 2 else 'missed'}), "
                         f"{rm:.2f}× MuJoCo ({'met' if rm > 1 else 'missed'})")
        out.append(f"- {n}, the same ≥ 2× faster than Pinocchio and faster than MuJoCo: "
                   + "; ".join(cells))
    return "\n".join(out)


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
    except OSError:
        return "?"


def ops_table():
    ghz = None
    for line in open("/proc/cpuinfo"):
        if line.startswith("cpu MHz"):
            ghz = float(line.split(":")[1]) / 1000
            break
    lines = [
        "| robot | parameters | derive + emit | rustc, emitted module | `mass_matrix` | `gravity` | `coriolis` | `dynamics` (M, G, C in one program) | at 1 op/cycle | machine code, `dynamics` | machine code, the three |",
        "|---|---|---:|---:|---|---|---|---|---:|---:|---:|",
    ]
    ctime = {}
    cpath = os.path.join(BUILD, "compile.tsv")
    if os.path.exists(cpath):
        for line in open(cpath):
            if line.strip():
                name, cpu, _wall = line.split("\t")
                ctime[name] = float(cpu)
    # Machine-code size of each emitted function in the timer binary (fat LTO, target-cpu=native).
    size = {}
    nm = subprocess.run(["nm", "-C", "-S", TIMER], capture_output=True, text=True).stdout
    for line in nm.splitlines():
        m = re.match(r"\S+ (\S+) \S+ <pdac_compare_timer::(\w+)::(Robot\w*) as .*>::(\w+)$", line)
        if m:
            size[(m.group(2), m.group(3), m.group(4))] = int(m.group(1), 16)
    rows = [(r, "") for r in manifest()]
    rows += [(r, "precomputed: ") for r in manifest()
             if any(o.startswith("| `precomputed: ") for o in r["ops"])]
    for r, prefix in rows:
        cells, total = [], 0
        for fn in ["mass_matrix", "gravity", "coriolis", "dynamics"]:
            row = next(o for o in r["ops"] if o.startswith(f"| `{prefix}{fn}"))
            parts = [c.strip() for c in row.strip("|").split("|")]
            emitted, kinds = int(parts[2]), parts[3]
            k = {}
            for v in kinds.split(", "):
                num, what = v.split(" ", 1)
                k[what.split(" in ")[0]] = int(num)
            calls = re.search(r"in (\d+) calls", kinds)
            calls = f" ({calls.group(1)} calls)" if calls else ""
            if fn == "dynamics":
                total = emitted
            cells.append(f"{emitted}: {k['add']}+ {k['mul']}× {k['div']}÷ {k['sqrt']}√ "
                         f"{k['sin/cos']} trig{calls}")
        base = r["name"].replace("_folded", "").replace("_angles", "")
        mode = ("folded" if r["name"].endswith("_folded")
                else "angles folded" if r["name"].endswith("_angles") else "named")
        if prefix:
            pre = next(o for o in r["ops"] if o.startswith("| `precompute()"))
            pre_ops = [c.strip() for c in pre.strip("|").split("|")][2]
            mode = f"named, precomputed ({pre_ops} operations once)"
        floor = f"{total / ghz:.0f} ns" if ghz else "?"
        ct = f"{ctime[r['name']]:.1f} s" if r["name"] in ctime else "—"

        def code(fns):
            ty = "RobotPrecomputed" if prefix else "Robot"
            fns = [(r["name"], ty, f) for f in fns]
            return (f"{sum(size[k] for k in fns) / 1024:.0f} KiB" if all(k in size for k in fns)
                    else "— (inlined)")

        lines.append(f"| {base} | {mode} | {r['emit_ms']:.0f} ms | {ct} | " + " | ".join(cells)
                     + f" | {floor} | {code(['dynamics'])} | "
                     + f"{code(['mass_matrix', 'gravity', 'coriolis'])} |")
    return "\n".join(lines), ghz


def l1i():
    text = sh("lscpu | sed -n 's/^L1i cache: *//p'")
    m = re.match(r"(\d+) KiB \((\d+) instances\)", text)
    return f"{int(m.group(1)) // int(m.group(2))} KiB a core" if m else text


def write_doc():
    import mujoco
    import pinocchio

    samples = load_samples()
    run = open(os.path.join(BUILD, "times", "run.txt")).read().split("\n")
    t0, *load0 = run[0].split()
    t1, *load1 = run[1].split()
    check_lines = open(os.path.join(BUILD, "check.txt")).read().strip().split("\n")
    ops, ghz = ops_table()
    cpu = sh("lscpu | sed -n 's/^Model name: *//p'")
    ncpu = sh("nproc")
    versions = (f"Pinocchio {pinocchio.__version__} (PyPI `pin`), MuJoCo {mujoco.__version__} (PyPI "
                f"`mujoco`), {sh('rustc -V')}, {sh('g++ --version | head -1')}, "
                f"Python {platform.python_version()}")
    text = f"""{SECTION}

`{COMMAND}` (not part of `cargo test`; from a clean clone `bench/compare/run.sh` makes `bench/compare/.venv`, installs
`pin==4.1.0`, `mujoco==4.0.1`, `cmeel-eigen==3.4.1` and `cmeel-urdfdom-headers==3.0.0`, builds the
programs below and writes this section). Run {t0[:10]}, {t0[11:19]}–{t1[11:19]} UTC, on this
project's machine: {cpu}, {ncpu} cores{f', {ghz:.2f} GHz' if ghz else ''}, shared with other work
(load average {' '.join(load0)} at the start, {' '.join(load1)} at the end). {versions}.

**Robots.** The paper's 3-link model (`robots/gorilla2/sagittal.urdf`), the 5-link planar biped
(`robots/rabbit/rabbit.urdf`, a tree: two legs from the stance hip) and spatial serial chains of 6,
12 and 24 revolute joints from `pdac_codegen::synthetic::serial_chain(n, 1)` (axes cycling x, y,
z and the oblique (0.6, 0, 0.8); joint frames rotated by random roll-pitch-yaw; full inertia
tensors). Every program reads the same URDF file (MuJoCo's copy adds only the `<mujoco>
<compiler fusestatic="false" balanceinertia="false" .../>` block, and a principal moment of 1e-9
instead of 0 where the biped's thin rods have izz = 0, which MuJoCo refuses and which no joint of
that planar model turns about) and the same {NSTATES} random
states (q ∈ [−π, π], q̇ ∈ [−2, 2], τ ∈ [−5, 5], seed {SEED}); joints are matched by name.

**What runs.**
- *pdac*: the code `pdac_codegen::emit::emit` writes for each URDF from the derivation `pdac
  codegen` uses (named parameters, read from `self.params` at run time, as shipped in
  `generated/`); *pdac, named, precomputed*: that model's `Robot::precompute()`, which computes
  the parameter-only subexpressions (joint-origin rotations and their sines and cosines, products of
  masses and lengths) once, as a library's model holds its placements and inertias, so that each
  call computes only what depends on q and q̇ (the 3-link model and the biped have almost nothing to
  precompute: where the emitter leaves `precompute` out, the plain model is timed);
  *pdac, named, angles folded*: the named model with the joint-origin angles folded into
  numeric rotations (`ParamMode::SymbolicFoldedAngles`: masses, lengths, inertias and gravity still
  named); *pdac, folded*: every number folded in (`ParamMode::Numeric`), the code specialised to
  the robot's values.
  `bench/compare/rust/` (its own workspace), fat LTO, `-C target-cpu=native`. M = `mass_matrix`,
  G = `gravity`, C = `coriolis`, C q̇ + G = `coriolis` and `gravity`; M + G + C = `dynamics`, one
  emitted straight-line program for the three (`FullModel::dynamics`; the timer checks it against
  the three separate calls to 1e-12 first); forward dynamics = `dynamics` and a Cholesky solve
  written in the timer (not emitted code). Every emitted function computes one `sin_cos` per
  distinct angle, compound angles expanded by angle addition.
- *Pinocchio*, two builds of `bench/compare/pin_bench.cpp`: header-only, `g++ -O3 -march=native`,
  the model rebuilt in C++ from a dump of the one the wheel's URDF parser built (the wheel's parser
  cannot share a program with an AVX build of the headers); and against the wheel's
  `libpinocchio_default` (its explicit instantiations) and URDF parser, `-O3`, as a user of the
  wheel gets it. M = `crba`, G = `computeGeneralizedGravity`, C q̇ + G = `nonLinearEffects`, M + G
  + C = `crba` + `nonLinearEffects`, forward dynamics = `aba` (default conventions).
- *MuJoCo*, `bench/compare/mj_bench.c` against the wheel's `libmujoco.so.4.0.1`, `gcc -O2`; each
  call copies q (and q̇) into `mjData`, then M = `mj_kinematics`, `mj_comPos`, `mj_crb`,
  `mj_fullM`; C q̇ + G = `mj_kinematics`, `mj_comPos`, `mj_comVel`, `mj_rne(flg_acc = 0)`
  (`qfrc_bias`); G = the same at q̇ = 0; M + G + C = both, sharing the kinematics; forward dynamics
  = those with `mj_factorM` and `mj_solveM` for M⁻¹(τ − bias). No collision, constraints or
  passive forces.

**Agreement, checked before timing** (M, g = +∂V/∂q = −G, C q̇ + g and q̈ of every program on
every state against header-only Pinocchio; the run stops above {TOL:g}):

{chr(10).join('- ' + l for l in check_lines)}

**Timing.** {ROUNDS} rounds; in each, every program runs once per robot (the order rotated from
round to round), pinned with `taskset -c {CORE}`; it warms up and calibrates each function to about
{BATCH_MS:g} ms a batch, then times {BATCHES} batches with its functions interleaved, each call on
the next of the {NSTATES} states. Medians over all {ROUNDS * BATCHES} batches of all rounds, ns per
call. Ratios are against *pdac, named, precomputed* and *pdac, folded*, Pinocchio's the faster
of its two builds.

{table(samples)}

**Performance targets** (from this run):

{targets(samples)}

**Operation counts of the emitted functions** (after CSE, per function, as the emitted module's
header counts them; "trig" counts sines and cosines, "calls" the `sin_cos` calls that compute
them; with named parameters they include those of the joint-origin angles, up to 3 per joint of
the chains; `dynamics` is the one program for M, G and C, and its count is the one costed; the
"named, precomputed" rows count what each call of the precomputed model computes, beside what
`precompute()` computes once) and
what it would cost at one operation per
cycle{f' at {ghz:.2f} GHz' if ghz else ''} (a sine or cosine counted as one operation, though a
call costs tens of cycles).
"derive + emit" is pdac-compare-gen's time, from the URDF text to formatted source; "rustc" the
CPU time (user + sys) of `rustc -C opt-level=3 -C codegen-units=1 -C target-cpu=native` compiling
that module alone as an rlib; "machine code" the size of `dynamics`, and of the three separate
functions together, in the timer binary (`nm`), to set beside the L1 instruction cache ({l1i()}). The core issues more than one floating-point operation a cycle, so a measured time can be
below the one-operation-a-cycle figure:

{ops}
"""
    doc = open(DOC).read()
    i = doc.find(SECTION)
    if i >= 0:
        j = doc.find("\n## ", i + len(SECTION))
        doc = doc[:i] + text + (doc[j + 1:] if j >= 0 else "")
    else:
        doc = doc.rstrip("\n") + "\n\n" + text
    open(DOC, "w").write(doc)
    print(f"wrote the section to {DOC}")


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "prepare":
        prepare()
    elif cmd == "check":
        check()
    elif cmd == "time":
        time_all()
    elif cmd == "compile-times":
        compile_times()
    elif cmd == "table":
        print(table(load_samples()))
        print(targets(load_samples()))
    elif cmd == "write-doc":
        write_doc()
    else:
        print(__doc__)
        sys.exit(2)
