//! Small versions of the robustness studies (`pdac study`): with no
//! disturbance every walk survives; the same seed gives the same numbers; shards merge into the
//! unsharded result (also through their JSON); the stability analysis agrees with the reduced
//! model's. Short walks (8 steps) and a coarser integration step keep this under a minute.

use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_sim::study::{self, StudyConfig, StudyKind, StudyResult};

const KINDS: [StudyKind; 4] = [
    StudyKind::ModelError,
    StudyKind::Sensing,
    StudyKind::Push,
    StudyKind::Stability,
];

fn small(kind: StudyKind, trials: usize, scale: f64) -> StudyConfig {
    StudyConfig {
        trials,
        seed: 7,
        steps: 8,
        dt: 5e-4,
        scale,
        map_n: if kind == StudyKind::Stability { 0 } else { 2 },
        analysis: false,
        ..StudyConfig::new(kind)
    }
}

#[test]
fn no_disturbance_everything_survives() {
    for kind in KINDS {
        let cfg = small(kind, 50, 0.0);
        let r = study::run(&Gorilla2::default(), &cfg, || {});
        let (p, e) = study::trial_survival(&r);
        assert_eq!(p.n, 50, "{kind:?}");
        assert_eq!((p.survived, e.survived), (50, 50), "{kind:?}: {r:?}");
        let (mp, me) = study::map_rates(&r).unwrap_or_default();
        for v in mp.iter().chain(me.iter()).flatten() {
            assert_eq!(*v, 1.0, "{kind:?} map");
        }
    }
}

#[test]
fn same_seed_same_numbers_and_shards_merge() {
    for kind in KINDS {
        let cfg = small(kind, 48, 1.0);
        let whole = study::run(&Gorilla2::default(), &cfg, || {});
        assert_eq!(whole.jobs.len(), cfg.jobs());
        let parts: Vec<StudyResult> = (0..3)
            .map(|i| {
                let r = study::run(
                    &Gorilla2::default(),
                    &StudyConfig {
                        shard: (i, 3),
                        ..cfg
                    },
                    || {},
                );
                // Through the JSON text a shard is written as.
                let text = serde_json::to_string_pretty(&r.to_json()).expect("JSON");
                let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
                StudyResult::from_json(&v).expect("shard JSON reads back")
            })
            .collect();
        let merged = study::merge(&parts).expect("shards merge");
        assert_eq!(
            merged, whole,
            "{kind:?}: merged shards differ from the whole study"
        );
        assert_eq!(merged.to_json(), whole.to_json());
        // A disturbance of this size makes some walks fall for the push study at least, and
        // the trials differ from each other.
        let distinct = whole
            .jobs
            .windows(2)
            .filter(|w| w[0].params != w[1].params)
            .count();
        assert!(distinct > 0, "{kind:?}: the trials are all alike");
        assert!(
            study::merge(&parts[..2]).is_err(),
            "a missing shard is refused"
        );
    }
}

#[test]
fn stability_analysis_against_the_reduced_model() {
    let cfg = StudyConfig {
        trials: 0,
        analysis: true,
        bisect_iters: 2,
        ..small(StudyKind::Stability, 0, 1.0)
    };
    let a = study::analysis(&Gorilla2::default(), &cfg).expect("analysis");
    assert_eq!(a.gains.len(), 2);
    for g in &a.gains {
        // The reduced model's stabilised map is dead-beat; the full plant's measured constant
        // settles within a step or two: every eigenvalue well inside the unit circle.
        assert!(g.reduced_eigenvalue.abs() < 1e-6, "{g:?}");
        assert!(g.full_c_derivative.abs() < 0.5, "{g:?}");
        assert_eq!(g.eigenvalues.len(), 6);
        for (re, im) in &g.eigenvalues {
            assert!(re.hypot(*im) < 0.5, "{g:?}");
        }
        assert!(g.recovered_up > 0.25 && g.recovered_down > 0.25, "{g:?}");
    }
}

/// The falls a shard may record: the simulator's codes, alone or with the details `Display`
/// writes, or a walk's error; nothing else (the summary prints them).
#[test]
fn falls_read_back_are_the_simulators() {
    use pdac_sim::plant::FallReason;
    for c in study::fall_codes() {
        assert!(study::is_fall_code(c), "{c}");
    }
    for f in [
        FallReason::FellBackward { theta: -0.1 },
        FallReason::Stalled { time: 10.5 },
        FallReason::Flight { theta: 0.2 },
        FallReason::StepTooShort { time: 1e-4 },
        FallReason::LateralController("over_the_top"),
        FallReason::NumericalFailure,
    ] {
        assert!(study::is_fall_code(&f.to_string()), "{f}");
    }
    assert!(study::is_fall_code("walk_error: gait design failed"));
    for bad in [
        "over\u{1b}[2J\u{9b}the\ntop",
        "",
        "fell_backwards",
        "flight!",
        "walk_error: ",
        "walk_error",
        "flight ()",
    ] {
        assert!(!study::is_fall_code(bad), "{bad:?}");
    }
}

/// A shard read back is checked (`StudyResult::check`): what `run` writes passes, for every
/// kind, with a map and sharded (the merge test above), and a tampered one names its field.
#[test]
fn shards_read_back_are_checked() {
    let cfg = small(StudyKind::Push, 3, 1.0);
    let r = study::run(
        &Gorilla2::default(),
        &StudyConfig {
            shard: (1, 2),
            ..cfg
        },
        || {},
    );
    r.check().expect("what run writes passes");
    let mut v = r.to_json();
    v["jobs"][0]["cell"] = serde_json::json!([5, 0]);
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(e.contains("jobs[0].cell"), "{e}");
    let mut v = r.to_json();
    v["config"]["map_n"] = 1_000_000_000u64.into();
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(e.contains("config.map_n: at most 101"), "{e}");
    let mut v = r.to_json();
    v["shard"] = serde_json::json!([1, 1u64 << 63]);
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(e.starts_with("shard:"), "{e}");
    // Its serde `Deserialize` checks it too (there is no unchecked way to read one).
    let mut v = r.to_json();
    v["config"]["map_n"] = 1_000_000_000u64.into();
    let e = serde_json::from_value::<StudyResult>(v)
        .unwrap_err()
        .to_string();
    assert!(e.contains("config.map_n: at most 101"), "{e}");
    assert_eq!(
        serde_json::from_value::<StudyResult>(r.to_json()).expect("reads back"),
        r
    );
    // The fall must be there (`null` for none), a fall and a name are the simulator's.
    let mut v = r.to_json();
    v["jobs"][0]["paper"]
        .as_object_mut()
        .expect("an outcome")
        .remove("fall");
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(e.contains("missing field `fall`"), "{e}");
    let mut v = r.to_json();
    v["jobs"][0]["exact"]["fall"] = "flight (".into();
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(
        e.starts_with("jobs[0].exact.fall: not a fall the simulator records"),
        "{e}"
    );
    let mut v = r.to_json();
    v["jobs"][0]["params"][0][0] = "impulses".into();
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(e.starts_with("jobs[0].params: not the disturbance"), "{e}");
    let mut v = r.to_json();
    v["config"]["kind"] = "pushes".into();
    let e = StudyResult::from_json(&v).unwrap_err().to_string();
    assert!(
        e.starts_with("not a study result: unknown variant `pushes`"),
        "{e}"
    );
}

/// The choices of the JSON are enums whose serde names are the strings the files have.
#[test]
fn choices_have_their_json_names() {
    use pdac_sim::plant::FallReason;
    use study::{Fall, FallCode, Param, StudyGain};
    let name = |v: serde_json::Value| v.as_str().expect("a name").to_string();
    for kind in KINDS {
        let json = serde_json::to_value(kind).expect("JSON");
        assert_eq!(name(json.clone()), kind.name());
        assert_eq!(StudyKind::from_name(kind.name()), Some(kind));
        assert_eq!(serde_json::from_value::<StudyKind>(json).ok(), Some(kind));
    }
    for g in StudyGain::BOTH {
        assert_eq!(name(serde_json::to_value(g).expect("JSON")), g.to_string());
    }
    assert_eq!(Param::from_name("delta_c"), Some(Param::DeltaC));
    assert_eq!(
        name(serde_json::to_value(Param::NoiseSeed).expect("JSON")),
        "noise_seed"
    );
    assert_eq!(Param::from_name("deltaC"), None);
    // Every fall reason has a code, named as the plant names it.
    for f in [
        FallReason::FellBackward { theta: -0.1 },
        FallReason::ThetaOutOfRange { theta: 2.0 },
        FallReason::HipTooLow { height: 0.1 },
        FallReason::ControllerUndefined { theta: 0.3 },
        FallReason::Stalled { time: 10.5 },
        FallReason::StabiliserUnreachable,
        FallReason::SingularImpact,
        FallReason::NumericalFailure,
        FallReason::LateralFell { phi: 0.4 },
        FallReason::LateralController("over_the_top"),
        FallReason::Flight { theta: 0.2 },
        FallReason::StepTooShort { time: 1e-4 },
        FallReason::Slipped { ratio: 1.25 },
    ] {
        let code = FallCode::of(&f);
        assert_eq!(code.name(), f.code());
        assert!(FallCode::ALL.contains(&code), "{f}");
        assert_eq!(FallCode::from_name(f.code()), Some(code));
        assert_eq!(
            name(serde_json::to_value(Fall::of(&f)).expect("JSON")),
            f.code()
        );
        // With its details, as `Display` writes them, it reads back as it was written.
        let text = f.to_string();
        let fall: Fall = text.parse().expect("a fall");
        assert_eq!(fall.to_string(), text);
        assert_eq!(
            serde_json::from_value::<Fall>(text.clone().into()).ok(),
            Some(fall)
        );
    }
    assert_eq!(FallCode::ALL.len(), 13);
    let e = Fall::WalkError("no gait".into());
    assert_eq!(e.to_string(), "walk_error: no gait");
    assert_eq!("walk_error: no gait".parse::<Fall>(), Ok(e));
    assert!(serde_json::from_value::<Fall>("flight!".into()).is_err());
}
