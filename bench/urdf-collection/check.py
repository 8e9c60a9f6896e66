#!/usr/bin/env python3
"""Check `pdac eval --urdf` against Pinocchio on a collection of URDFs written by others.

    check.py [options] PATH...          # URDF files, or folders searched for *.urdf
    check.py [options] --git REPO[@REV] # every *.urdf of a git repository (a mirror will do)

For every URDF:

1. Pinocchio loads it with `pin.buildModelFromUrdf(path)` (fixed base, no geometry); a file
   with <mimic> tags is loaded with `mimic=True`, the coupled model pdac's default
   `--mimic couple` is compared with. If Pinocchio's mimic model refuses the file (it wants a
   leader before its followers in its joint order), the coupled reference is made from the
   model without mimic and the URDF's tags (chains composed): q_full = S q + s0,
   M = S^T M_full S, g = S^T g_full, nle = S^T nle_full(q_full, S v), which agrees with the
   mimic model to 1e-16 where that loads. A file Pinocchio refuses is recorded
   'pinocchio refuses'; one with nv == 0, 'no moving joints' (pdac must still read it).
2. pdac reads it with its defaults (a probe with a q of the wrong length, whose error names
   pdac's joints before any derivation); if pdac refuses, again with `--inertia as-given`.
3. At STATES random states (fixed seed, the same for every file) pdac's M, G and C are
   compared with Pinocchio's, joints matched BY NAME (pdac's order is depth-first in URDF
   order, Pinocchio's may differ on trees):
      M  = crba(q), the full symmetric matrix (Pinocchio fills the upper triangle)
      G  = -computeGeneralizedGravity(q)               (pdac's G = -dV/dq, Pinocchio's g = +dV/dq)
      C  = nonLinearEffects(q, v) - computeGeneralizedGravity(q)   (C(q, qd) qd)
   A continuous joint (Pinocchio's nq = 2: cos θ, sin θ) gets pdac's angle θ through cos and
   sin; a joint of several DOF (floating, planar, spherical: nq != nv, nv > 1) has no pdac
   counterpart and is reported. The error of each quantity X is
      max|X_pdac - X_pin| / max(max|X_pin|, FLOOR)        (FLOOR = 1e-6, for X_pin ~ 0)
   and a file agrees when the largest over M, G, C and the states is <= TOL (1e-9).

Each pdac run has a timeout (300 s; its symbolic derivation grows with the DOF, and every run
derives again); a file stops at its first timeout. The per-file table (markdown) and a summary
go to stdout, and with --out to a file headed by the date, the commits and the versions.
"""

import argparse
import datetime
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
FLOOR = 1e-6

# Statuses, in the order the summary lists them.
AGREE = "agree"
AGREE_AS_GIVEN = "agree (--inertia as-given)"
DISAGREE = "disagree"
REFUSED = "pdac refuses"
TIMEOUT = "timeout"
CRASH = "pdac crash"
PIN_REFUSES = "pinocchio refuses"
NO_JOINTS = "no moving joints"


# --------------------------------------------------------------------------------------------
# pdac


class Run:
    """One pdac run: exit code (None on timeout), stdout, stderr lines, seconds."""

    def __init__(self, rc, out, err, secs):
        self.rc, self.out, self.err, self.secs = rc, out, err, secs

    @property
    def timed_out(self):
        return self.rc is None

    @property
    def warnings(self):
        return [l for l in self.err if ": warning: " in l]

    @property
    def error(self):
        """pdac's first error line (`error: …`), else the first line of stderr not a warning."""
        for l in self.err:
            if l.startswith("error: "):
                return l[len("error: ") :]
        rest = [l for l in self.err if ": warning: " not in l and l.strip()]
        return rest[0] if rest else "(exit %s, nothing on stderr)" % self.rc

    @property
    def panicked(self):
        return self.rc == 101 or any("panicked at" in l for l in self.err)


def run_pdac(pdac, args, timeout):
    t0 = time.monotonic()
    p = subprocess.Popen(
        [pdac] + args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        errors="replace",
        start_new_session=True,
    )
    try:
        out, err = p.communicate(timeout=timeout)
        rc = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the process group of this run only
        out, err = p.communicate()
        rc = None
    return Run(rc, out, err.splitlines(), time.monotonic() - t0)


PROBE = re.compile(r"^--q: expected (\d+) values \(joints (.*)\), got \d+$")


def pdac_joints(pdac, urdf, flags, n_guess, timeout):
    """pdac's joints of `urdf` under `flags`: (joints or None, the probe's Run).

    The probe gives a q of the wrong length; pdac loads and checks the URDF, then refuses the q
    naming its joints, before deriving anything. If the names cannot be read back from that
    message (a name holding ', '), one evaluation at q = 0 gives them from its JSON."""
    zeros = ",".join(["0"] * (n_guess + 1))
    r = run_pdac(pdac, ["eval", "--urdf", urdf, "--q", zeros, "--json"] + flags, timeout)
    if r.timed_out or r.panicked:
        return None, r
    if r.rc == 0:
        return json.loads(r.out)["joints"], r
    m = PROBE.match(r.error)
    if not m:
        return None, r  # refused before the q: a refusal of the URDF
    k, names = int(m.group(1)), m.group(2)
    joints = names.split(", ") if names else []
    if len(joints) == k:
        return joints, r
    zeros = ",".join(["0"] * k)
    r2 = run_pdac(pdac, ["eval", "--urdf", urdf, "--q", zeros, "--qd", zeros, "--json"] + flags, timeout)
    if r2.rc != 0:
        return None, r2
    return json.loads(r2.out)["joints"], r


# --------------------------------------------------------------------------------------------
# Pinocchio


def mimic_tags(path):
    """{joint: (leader, multiplier, offset)} of the URDF's <mimic> tags on non-fixed joints."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return {}
    tags = {}
    for j in root.findall("joint"):  # not the <joint> of a <transmission>
        m = j.find("mimic")
        if m is not None and j.get("type") != "fixed":
            tags[j.get("name")] = (
                m.get("joint"),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
    return tags


def first_line(e):
    s = str(e).strip().splitlines()
    return s[0] if s else type(e).__name__


class Reference:
    """Pinocchio's M, G, C in the coordinates of named one-DOF joints.

    Either a model whose DOF joints are the coordinates (no mimic, or Pinocchio's mimic model,
    where a mimic joint has nv = 0), or, when Pinocchio's mimic model refuses the file, the
    model without mimic restricted by the URDF's mimic tags: q_full = S q + s0,
    M = S^T M_full S, g = S^T g_full, nle = S^T nle_full(q_full, S v)."""

    def __init__(self, model, coupling=None):
        self.model, self.data = model, model.createData()
        self.coupling = coupling or {}  # mimic joint -> (independent leader, k, c), resolved
        self.ids = [i for i in range(1, model.njoints) if model.joints[i].nv > 0]
        self.names = [model.names[i] for i in self.ids if model.names[i] not in self.coupling]
        self.nv = len(self.names)

    def joint(self, name):
        i = self.model.getJointId(name)
        return self.model.joints[i] if i < self.model.njoints and self.model.joints[i].nv > 0 else None

    def multi_dof(self):
        m = self.model
        return [
            "%s (%s, nq %d, nv %d)" % (m.names[i], m.joints[i].shortname(), m.joints[i].nq, m.joints[i].nv)
            for i in self.ids
            if m.joints[i].nv != 1
        ]

    def sample(self, names, rng):
        """A state in pdac's coordinates: angles / displacements in the limits if finite."""
        q, v = [], []
        for n in names:
            j = self.joint(n)
            lo, hi = self.model.lowerPositionLimit[j.idx_q], self.model.upperPositionLimit[j.idx_q]
            if j.nq == 1 and math.isfinite(lo) and math.isfinite(hi) and hi > lo:
                q.append(rng.uniform(lo, hi))
            elif not j.shortname().startswith("JointModelP"):  # not PX, PY, PZ, PrismaticUnaligned
                q.append(rng.uniform(-math.pi, math.pi))
            else:
                q.append(rng.uniform(-0.5, 0.5))
            v.append(rng.uniform(-2.0, 2.0))
        return np.array(q), np.array(v)

    def values(self, names, q, v):
        """M, G = -g, C = nle - g in the coordinates `names`, at (q, v) in those coordinates."""
        m = self.model
        col = {n: k for k, n in enumerate(names)}
        S = np.zeros((m.nv, len(names)))
        qp = pin.neutral(m)
        for i in self.ids:
            j, n = m.joints[i], m.names[i]
            if n in self.coupling:
                leader, k, c = self.coupling[n]
                x, S[j.idx_v, col[leader]] = k * q[col[leader]] + c, k
            else:
                x, S[j.idx_v, col[n]] = q[col[n]], 1.0
            if j.nq == 1:
                qp[j.idx_q] = x
            elif j.nq == 2:  # continuous: (cos θ, sin θ)
                qp[j.idx_q : j.idx_q + 2] = [math.cos(x), math.sin(x)]
            else:
                raise ValueError("joint %s has nq = %d" % (n, j.nq))
        vp = S @ v
        M = pin.crba(m, self.data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(m, self.data, qp).copy()
        nle = pin.nonLinearEffects(m, self.data, qp, vp).copy()
        return S.T @ M @ S, -(S.T @ g), S.T @ (nle - g)


def resolve(tags, model):
    """The mimic tags resolved to independent leaders, or raises ValueError."""
    out = {}
    for j in tags:
        if model.getJointId(j) >= model.njoints:
            continue
        leader, k, c = tags[j]
        seen = {j}
        while leader in tags:
            if leader in seen:
                raise ValueError("mimic cycle through %s" % leader)
            seen.add(leader)
            l2, k2, c2 = tags[leader]
            leader, k, c = l2, k * k2, k * c2 + c
        i = model.getJointId(leader)
        if i >= model.njoints or model.joints[i].nv != 1:
            raise ValueError("%s mimics %s, not a one-DOF joint of the model" % (j, leader))
        out[j] = (leader, k, c)
    return out


def load_reference(path):
    """(Reference, pdac flags, note) or raises with Pinocchio's message."""
    tags = mimic_tags(path)
    if not tags:
        return Reference(pin.buildModelFromUrdf(path)), [], ""
    try:
        return Reference(pin.buildModelFromUrdf(path, mimic=True)), [], "mimic: Pinocchio's mimic model"
    except Exception as e:  # noqa: BLE001 - any refusal of Pinocchio's mimic model
        why = first_line(e)
    model = pin.buildModelFromUrdf(path)
    try:
        ref = Reference(model, resolve(tags, model))
        return ref, [], "mimic: S^T(.)S of Pinocchio's model without mimic (its mimic model refuses: %s)" % why
    except ValueError as e:
        return Reference(model), ["--mimic", "independent"], "mimic: compared uncoupled (%s; %s)" % (why, e)


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return math.inf, None
    if a.size == 0:
        return 0.0, None
    d = np.abs(a - b)
    if not np.all(np.isfinite(d)):
        return math.inf, np.unravel_index(np.argmax(~np.isfinite(d)), d.shape)
    return float(d.max() / max(float(np.abs(b).max()), FLOOR)), np.unravel_index(np.argmax(d), d.shape)


# --------------------------------------------------------------------------------------------
# One file


class StderrTo:
    """Captures file descriptor 2 (C++ messages) for the duration of a with block."""

    def __enter__(self):
        sys.stderr.flush()
        self.tmp = tempfile.TemporaryFile(mode="w+b")
        self.saved = os.dup(2)
        os.dup2(self.tmp.fileno(), 2)
        self.text = ""
        return self

    def __exit__(self, *exc):
        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        self.tmp.seek(0)
        self.text = self.tmp.read().decode("utf-8", "replace")
        self.tmp.close()
        return False


def check_file(path, label, args):
    res = check_one(path, label, args)
    # Messages name the file by its label, not the temporary copy.
    for k in ("note", "strict_error"):
        if isinstance(res.get(k), str):
            res[k] = res[k].replace(path + ": ", "").replace(path, label)
    return res


def check_one(path, label, args):
    res = {"file": label, "dof": "", "status": "", "err": None, "warnings": "", "note": "", "flags": []}
    try:
        with StderrTo() as cpp:  # urdfdom says why on the C++ stderr, Python only that it failed
            ref, mimic_flags, note = load_reference(path)
    except Exception as e:  # noqa: BLE001 - Pinocchio's refusal, whatever its type
        why = [l.strip() for l in cpp.text.splitlines() if l.strip() and not l.strip().startswith("at line")]
        res.update(status=PIN_REFUSES, note=" ".join([first_line(e)] + why))
        # pdac on a file Pinocchio refuses: it must refuse it cleanly too (or read it).
        r = run_pdac(args.pdac, ["eval", "--urdf", path, "--q", "", "--json"], args.timeout)
        res["note"] = join(res["note"], pdac_says(r, empty=False))
        res["panic"] = r.panicked
        res["warnings"] = len(r.warnings)
        return res
    res["note"] = note
    res["dof"] = ref.nv
    if ref.nv == 0:
        # Nothing to compare; pdac must still read it quietly as an empty model.
        r = run_pdac(args.pdac, ["eval", "--urdf", path, "--json"] + mimic_flags, args.timeout)
        res.update(status=NO_JOINTS, warnings=len(r.warnings))
        res["note"] = pdac_says(r, empty=True)
        res["panic"] = r.panicked
        return res

    # pdac's joints, with its defaults, then with --inertia as-given.
    flags = list(mimic_flags)
    joints, probe = pdac_joints(args.pdac, path, flags, ref.nv, args.timeout)
    status_ok = AGREE
    if joints is None and not probe.timed_out and not probe.panicked:
        res["strict_error"] = probe.error
        flags = mimic_flags + ["--inertia", "as-given"]
        joints, probe2 = pdac_joints(args.pdac, path, flags, ref.nv, args.timeout)
        if joints is None and (probe2.timed_out or probe2.panicked):
            probe = probe2  # reported below
        elif joints is None:
            res.update(status=REFUSED, note=join(note, probe.error))
            if probe2.error != probe.error:
                res["note"] = join(res["note"], "with --inertia as-given: " + probe2.error)
            res["panic"] = probe2.panicked
            return res
        else:
            status_ok = AGREE_AS_GIVEN
            probe = probe2
    # The warnings of the run that read the file (with as-given, one more per link it keeps).
    res["warnings"] = len(probe.warnings)
    res["warning_lines"] = probe.warnings
    if probe.timed_out:
        res.update(status=TIMEOUT, note=join(note, "probe > %g s" % args.timeout))
        return res
    if probe.panicked:
        res.update(status=CRASH, note=join(note, probe.error), panic=True, stderr=probe.err)
        return res
    res["flags"] = flags

    # Joints by name.
    missing = [n for n in joints if ref.joint(n) is None or n in ref.coupling]
    extra = sorted(set(ref.names) - set(joints))
    multi = ref.multi_dof()
    if missing or extra or multi:
        why = []
        if missing:
            why.append("pdac's joints not among Pinocchio's: " + ", ".join(missing))
        if extra:
            why.append("Pinocchio's joints pdac lacks: " + ", ".join(extra))
        if multi:
            why.append("joints of several DOF in Pinocchio: " + ", ".join(multi))
        res.update(status=DISAGREE, dof="%d/%d" % (len(joints), ref.nv), note=join(note, "; ".join(why)))
        return res
    res["dof"] = len(joints)

    # The states.
    rng = np.random.default_rng(args.seed)
    worst, where = 0.0, ""
    secs = []
    for s in range(args.states):
        q, v = ref.sample(joints, rng)
        r = run_pdac(
            args.pdac,
            ["eval", "--urdf", path, "--q", vec(q), "--qd", vec(v), "--json"] + flags,
            args.timeout,
        )
        secs.append(r.secs)
        if r.timed_out:
            res.update(status=TIMEOUT, note=join(note, "eval > %g s (state %d)" % (args.timeout, s + 1)))
            return res
        if r.panicked or r.rc != 0:
            res.update(
                status=CRASH if r.panicked else REFUSED,
                note=join(note, "at state %d: %s" % (s + 1, r.error)),
                panic=r.panicked,
                stderr=r.err,
            )
            return res
        out = json.loads(r.out)
        if out["joints"] != joints:
            res.update(status=DISAGREE, note=join(note, "pdac's joints changed between runs"))
            return res
        M, G, C = ref.values(joints, q, v)
        for name, a, b in [("M", out["M"], M), ("G", out["G"], G), ("C", out["C"], C)]:
            e, at = rel(a, b)
            if e > worst:
                worst = e
                where = "%s%s at state %d" % (name, entry(at, joints), s + 1)
                if name in "GC" and rel(a, -np.asarray(b))[0] <= args.tol:
                    where += " (pdac's %s is minus the convention's)" % name
    res["err"] = worst
    res["secs"] = max(secs) if secs else None
    if worst <= args.tol:
        res["status"] = status_ok
        if status_ok == AGREE_AS_GIVEN:
            res["note"] = join(note, "strict: " + res["strict_error"])
    else:
        res.update(status=DISAGREE, note=join(note, "worst: " + where))
        if status_ok == AGREE_AS_GIVEN:
            res["note"] = join(res["note"], "strict: " + res["strict_error"])
    return res


def pdac_says(r, empty):
    if r.timed_out:
        return "pdac: timeout"
    if r.panicked:
        return "pdac panics: " + r.error
    if r.rc != 0:
        return "pdac: " + r.error
    out = json.loads(r.out)
    if empty and out["joints"]:
        return "pdac finds joints %s" % ", ".join(out["joints"])
    return "pdac: empty model too" if empty else "pdac reads it (%d joints)" % len(out["joints"])


def entry(at, joints):
    if at is None:
        return ""
    return "[" + ",".join(joints[k] for k in at) + "]"


def vec(x):
    return ",".join(repr(float(t)) for t in x)


def join(a, b):
    return "%s; %s" % (a, b) if a and b else (a or b)


# --------------------------------------------------------------------------------------------
# Collection, table, summary


def collect(paths):
    files = []
    for p in paths:
        if os.path.isdir(p):
            for d, _, names in os.walk(p):
                files += [os.path.join(d, n) for n in names if n.endswith(".urdf")]
        else:
            files.append(p)
    return sorted(files)


def extract_git(spec, dest):
    """Every *.urdf of REPO at REV (default HEAD) under dest; returns (files, labels, commit)."""
    repo, _, rev = spec.partition("@")
    rev = rev or "HEAD"
    git = ["git", "-C", repo]
    commit = subprocess.check_output(git + ["rev-parse", rev], text=True).strip()
    names = subprocess.check_output(git + ["ls-tree", "-r", "--name-only", commit], text=True).splitlines()
    files, labels = [], []
    for n in sorted(x for x in names if x.endswith(".urdf")):
        out = os.path.join(dest, n)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out, "wb") as f:
            f.write(subprocess.check_output(git + ["show", "%s:%s" % (commit, n)]))
        files.append(out)
        labels.append(n)
    return files, labels, commit


def fmt_err(e):
    return "" if e is None else ("inf" if math.isinf(e) else "%.1e" % e)


def cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def table(results):
    lines = [
        "| file | DOF | status | max rel. error | warnings | pdac s | reason / note |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        secs = "" if r.get("secs") is None else "%.2f" % r["secs"]
        lines.append(
            "| %s | %s | %s | %s | %s | %s | %s |"
            % (cell(r["file"]), r["dof"], r["status"], fmt_err(r["err"]), r["warnings"], secs, cell(r["note"]))
        )
    return "\n".join(lines)


def summary(results, tol):
    n = len(results)
    count = lambda *st: sum(r["status"] in st for r in results)  # noqa: E731
    loads = n - count(PIN_REFUSES)
    moving = loads - count(NO_JOINTS)
    out = [
        "%d URDFs; Pinocchio loads %d (%d with moving joints, %d without)." % (n, loads, moving, count(NO_JOINTS)),
        "pdac with its defaults reads and agrees to %g (relative): %d of %d." % (tol, count(AGREE), moving),
        "Only with --inertia as-given: %d." % count(AGREE_AS_GIVEN),
        "pdac refuses: %d; disagrees: %d; timeouts: %d; crashes: %d."
        % (count(REFUSED), count(DISAGREE), count(TIMEOUT), count(CRASH)),
    ]
    worst = [r["err"] for r in results if r["status"] in (AGREE, AGREE_AS_GIVEN)]
    if worst:
        out.append("Largest error among the agreeing files: %.1e." % max(worst))
    problems = [r for r in results if r["status"] not in (AGREE, NO_JOINTS)]
    if problems:
        out.append("")
        out.append("Every file not agreeing with pdac's defaults, and why:")
        out.append("")
        for r in problems:
            out.append("- `%s` (%s): %s" % (r["file"], r["status"], r["note"] or fmt_err(r["err"])))
    panics = [r for r in results if r.get("panic")]
    if panics:
        out.append("")
        out.append("Panics:")
        for r in panics:
            out.append("- `%s`: %s" % (r["file"], r["note"]))
    return "\n".join(out)


def git_out(repo, *a):
    try:
        return subprocess.check_output(["git", "-C", repo] + list(a), text=True, stderr=subprocess.DEVNULL).strip()
    except (subprocess.CalledProcessError, FileNotFoundError):
        return None


def mtime(prog):
    path = prog if os.sep in prog else shutil.which(prog)
    try:
        t = os.path.getmtime(path)
    except (OSError, TypeError):
        return "unknown"
    return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S +0000")


def default_pdac():
    for p in [os.environ.get("PDAC"), os.path.join(ROOT, "target", "release", "pdac")]:
        if p and os.access(p, os.X_OK):
            return p
    return shutil.which("pdac") or "pdac"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help="URDF files or folders (searched for *.urdf)")
    ap.add_argument("--git", help="REPO[@REV]: every *.urdf of a git repository (bare mirrors too)")
    ap.add_argument("--pdac", default=default_pdac(), help="pdac binary (default: $PDAC, target/release/pdac, PATH)")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per pdac run (default 300)")
    ap.add_argument("--states", type=int, default=3, help="random states per file (default 3)")
    ap.add_argument("--seed", type=int, default=2026, help="seed of the states (default 2026)")
    ap.add_argument("--tol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")
    ap.add_argument("--out", help="also write the table and summary (markdown) to this file")
    ap.add_argument("--json", help="also write the per-file results as JSON to this file")
    args = ap.parse_args()
    if not args.paths and not args.git:
        ap.error("give URDF files or folders, or --git REPO")

    tmp = tempfile.mkdtemp(prefix="pdac-urdf-collection-")
    try:
        files, labels, commit = [], [], None
        if args.git:
            files, labels, commit = extract_git(args.git, tmp)
        more = collect(args.paths)
        files += more
        labels += more
        results = []
        for f, label in zip(files, labels):
            t0 = time.monotonic()
            r = check_file(f, label, args)
            r["wall"] = time.monotonic() - t0
            results.append(r)
            print(
                "%-60s %5s  %-28s %8s  %5.1f s" % (label, r["dof"], r["status"], fmt_err(r["err"]), r["wall"]),
                file=sys.stderr,
                flush=True,
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    body = table(results) + "\n\n" + summary(results, args.tol) + "\n"
    print(body)
    if args.out:
        pdac_commit = git_out(ROOT, "rev-parse", "HEAD")
        dirty = git_out(ROOT, "status", "--porcelain", "--untracked-files=no")
        head = [
            "# pdac against Pinocchio on a collection of URDFs",
            "",
            "- date: %s" % datetime.date.today().isoformat(),
            "- collection: %s" % (("%s at commit %s" % (args.git.partition("@")[0], commit)) if args.git else ", ".join(args.paths)),
            "- pdac: repository HEAD %s (committed %s)%s; binary %s (modified %s)"
            % (
                pdac_commit,
                git_out(ROOT, "log", "-1", "--format=%ci"),
                ", tracked files with uncommitted changes" if dirty else "",
                args.pdac,
                mtime(args.pdac),
            ),
            "- Pinocchio %s, numpy %s, Python %s" % (pin.__version__, np.__version__, sys.version.split()[0]),
            "- %d states per file (seed %d), tolerance %g relative (floor %g), timeout %g s per pdac run"
            % (args.states, args.seed, args.tol, FLOOR, args.timeout),
            "- command: `%s`" % " ".join(["bench/urdf-collection/check.py"] + sys.argv[1:]),
            "",
            "DOF: the coordinates compared (pdac's, matched by name to Pinocchio's), or Pinocchio's nv "
            "when nothing was compared. Max rel. error: max|X_pdac - X_pin| / max(max|X_pin|, %g) over "
            "M, G = -g, C = nle - g and the states. Warnings: pdac's, from the run that read the file "
            "(with --inertia as-given, one per inconsistent inertia kept). pdac s: the slowest `pdac eval` "
            "(derivation and evaluation) of the file." % FLOOR,
            "",
        ]
        with open(args.out, "w") as f:
            f.write("\n".join(head) + "\n" + body)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1, default=str)
            f.write("\n")


if __name__ == "__main__":
    main()
