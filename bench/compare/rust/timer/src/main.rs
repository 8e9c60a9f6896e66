//! Times pdac's emitted full models on the comparison's states (bench/compare).
//!
//! ```text
//! pdac-compare-timer check ROBOT STATES OUT     # write M, g, nle, qdd per state to OUT
//! pdac-compare-timer time ROBOT STATES BATCHES BATCH_MS
//! ```
//!
//! `ROBOT` is a module of `bench/compare/build/emitted/` (written by pdac-compare-gen), e.g.
//! `chain6` or `chain6_folded`; `chain6_pre` is `chain6`'s `Robot::precompute()`. `STATES` is
//! the harness's states file: a line `nv nstates`, a
//! line of joint names, then one line a state, q, q̇ and τ, in that order of joints. Outputs are
//! in Pinocchio's conventions, so that the harness compares like with like: g = +∂V/∂q = −G,
//! nle = C(q,q̇)q̇ + g, and qdd solves M q̈ + nle = τ.
//!
//! What is timed, per call (each call takes the next state, round robin):
//! `M` mass_matrix; `G` gravity; `C` coriolis; `NLE` coriolis + gravity; `MGC` the three in
//! one call (`FullModel::dynamics`, one emitted program); `FD` that call and a Cholesky solve of
//! M q̈ = τ − C q̇ + G (written here, not emitted). `check` writes what `dynamics` computes, after
//! checking that it equals the three separate calls to 1e-12.
//! `time` prints one line `FUNC NS_PER_CALL` per function and batch, the functions interleaved
//! within each batch.

use pdac_runtime::FullModel;
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

macro_rules! robots {
    ($($m:ident),* $(,)?) => {
        $(
            #[allow(dead_code, clippy::all)]
            mod $m {
                include!(concat!("../../../build/emitted/", stringify!($m), ".rs"));
            }
        )*
        fn dispatch(name: &str, args: &[String]) -> bool {
            // A model with nothing to precompute is timed as it is.
            if let Some(base) = name.strip_suffix("_pre") {
                return dispatch_precomputed(base, args) || dispatch(base, args);
            }
            $(
                if name == stringify!($m) {
                    run(&$m::Robot::default(), args);
                    return true;
                }
            )*
            false
        }
    };
}

robots!(
    paper3link,
    paper3link_folded,
    paper3link_angles,
    rabbit5,
    rabbit5_folded,
    rabbit5_angles,
    chain6,
    chain6_folded,
    chain6_angles,
    chain12,
    chain12_folded,
    chain12_angles,
    chain24,
    chain24_folded,
    chain24_angles,
);

/// `NAME_pre`: the named model's `Robot::precompute()`, for the models listed (by
/// pdac-compare-gen) in `build/emitted/precomputed.rs`.
macro_rules! precomputed {
    ($($m:ident),* $(,)?) => {
        fn dispatch_precomputed(name: &str, args: &[String]) -> bool {
            $(
                if name == stringify!($m) {
                    run(&$m::Robot::default().precompute(), args);
                    return true;
                }
            )*
            false
        }
    };
}

include!("../../../build/emitted/precomputed.rs");

struct State<const N: usize> {
    q: [f64; N],
    v: [f64; N],
    tau: [f64; N],
}

fn read_states<const N: usize, R: FullModel<N>>(path: &str) -> Vec<State<N>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let mut lines = text.lines();
    let head: Vec<usize> = lines
        .next()
        .expect("header")
        .split_whitespace()
        .map(|x| x.parse().expect("nv nstates"))
        .collect();
    assert_eq!(
        head[0], N,
        "states file has nv = {}, robot has {N}",
        head[0]
    );
    let names: Vec<&str> = lines
        .next()
        .expect("joint names")
        .split_whitespace()
        .collect();
    // Our q order is the URDF's; map by name all the same.
    let perm: Vec<usize> = R::JOINTS
        .iter()
        .map(|j| {
            names
                .iter()
                .position(|n| n == j)
                .unwrap_or_else(|| panic!("joint {j} not in the states file"))
        })
        .collect();
    let mut out = Vec::new();
    for line in lines.take(head[1]) {
        let x: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().expect("number"))
            .collect();
        assert_eq!(x.len(), 3 * N);
        let pick = |off: usize| -> [f64; N] { core::array::from_fn(|i| x[off + perm[i]]) };
        out.push(State {
            q: pick(0),
            v: pick(N),
            tau: pick(2 * N),
        });
    }
    out
}

/// Solves M x = b in place (M symmetric positive definite, only its lower triangle is read).
#[inline(always)]
fn cholesky_solve<const N: usize>(m: &mut [[f64; N]; N], b: &mut [f64; N]) {
    for j in 0..N {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        let d = d.sqrt();
        m[j][j] = d;
        let inv = 1.0 / d;
        for i in j + 1..N {
            let mut s = m[i][j];
            for k in 0..j {
                s -= m[i][k] * m[j][k];
            }
            m[i][j] = s * inv;
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= m[i][k] * b[k];
        }
        b[i] = s / m[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= m[k][i] * b[k];
        }
        b[i] = s / m[i][i];
    }
}

#[inline(always)]
fn forward<const N: usize, R: FullModel<N>>(r: &R, s: &State<N>) -> [f64; N] {
    let (mut m, g, c) = r.dynamics(&s.q, &s.v);
    let mut b: [f64; N] = core::array::from_fn(|i| s.tau[i] - c[i] + g[i]);
    cholesky_solve(&mut m, &mut b);
    b
}

fn run<const N: usize, R: FullModel<N>>(robot: &R, args: &[String]) {
    let states = read_states::<N, R>(&args[3]);
    // The parameters are data, as in a user's program: the optimiser must not fold them.
    let robot = black_box(robot);
    match args[1].as_str() {
        "check" => {
            let mut out = String::new();
            let line = |out: &mut String, tag: &str, v: &[f64]| {
                out.push_str(tag);
                for x in v {
                    out.push_str(&format!(" {x:.17e}"));
                }
                out.push('\n');
            };
            for s in &states {
                let (m, g, c) = robot.dynamics(&s.q, &s.v);
                let (m1, g1, c1) = (
                    robot.mass_matrix(&s.q),
                    robot.gravity(&s.q),
                    robot.coriolis(&s.q, &s.v),
                );
                let sep = m1.iter().flatten().chain(&g1).chain(&c1);
                let one = m.iter().flatten().chain(&g).chain(&c);
                for (x, y) in one.zip(sep) {
                    assert!(
                        (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                        "{}: dynamics() {x} differs from the separate calls' {y}",
                        args[2]
                    );
                }
                let flat: Vec<f64> = m.iter().flatten().copied().collect();
                line(&mut out, "M", &flat);
                let gp: Vec<f64> = g.iter().map(|x| -x).collect();
                line(&mut out, "g", &gp);
                let nle: Vec<f64> = (0..N).map(|i| c[i] - g[i]).collect();
                line(&mut out, "nle", &nle);
                line(&mut out, "qdd", &forward(robot, s));
            }
            std::fs::write(&args[4], out).expect("write check output");
        }
        "time" => {
            let batches: usize = args[4].parse().expect("BATCHES");
            let batch_ms: f64 = args[5].parse().expect("BATCH_MS");
            time_all(robot, &states, batches, batch_ms);
        }
        other => panic!("unknown mode {other}"),
    }
}

const FUNCS: [&str; 6] = ["M", "G", "C", "NLE", "MGC", "FD"];

#[inline(never)]
fn batch<const N: usize, R: FullModel<N>>(
    robot: &R,
    states: &[State<N>],
    f: usize,
    iters: usize,
) -> f64 {
    let ns = states.len();
    let mut k = 0usize;
    let t0 = Instant::now();
    for _ in 0..iters {
        let s = &states[k];
        k += 1;
        if k == ns {
            k = 0;
        }
        let q = black_box(&s.q);
        match f {
            0 => {
                black_box(robot.mass_matrix(q));
            }
            1 => {
                black_box(robot.gravity(q));
            }
            2 => {
                black_box(robot.coriolis(q, black_box(&s.v)));
            }
            3 => {
                black_box(robot.coriolis(q, black_box(&s.v)));
                black_box(robot.gravity(q));
            }
            4 => {
                black_box(robot.dynamics(q, black_box(&s.v)));
            }
            _ => {
                black_box(forward(robot, black_box(s)));
            }
        }
    }
    t0.elapsed().as_secs_f64() * 1e9 / iters as f64
}

fn time_all<const N: usize, R: FullModel<N>>(
    robot: &R,
    states: &[State<N>],
    batches: usize,
    batch_ms: f64,
) {
    // Warm-up and calibration: iterations per batch so that a batch lasts about batch_ms.
    let mut iters = [0usize; FUNCS.len()];
    for (f, it) in iters.iter_mut().enumerate() {
        let mut n = 64usize;
        loop {
            let t = batch(robot, states, f, n) * n as f64;
            if t > 20e6 {
                *it = ((batch_ms * 1e6 / (t / n as f64)) as usize).max(1);
                break;
            }
            n *= 2;
        }
    }
    let mut out = std::io::stdout().lock();
    for _ in 0..batches {
        for (f, name) in FUNCS.iter().enumerate() {
            let ns = batch(robot, states, f, iters[f]);
            writeln!(out, "{name} {ns:.3}").expect("stdout");
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!(
            "usage: pdac-compare-timer check ROBOT STATES OUT | time ROBOT STATES BATCHES BATCH_MS"
        );
        std::process::exit(2);
    }
    if !dispatch(&args[2], &args) {
        eprintln!("unknown robot {}", args[2]);
        std::process::exit(2);
    }
}
