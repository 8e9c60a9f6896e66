//! The robustness studies on the spatial plant (`pdac study --plant spatial`): a few trials of
//! a few steps run, the shards computed apart merge into the whole study's jobs bit for bit
//! (the same seed, the same numbers), a lateral push moves the lateral plane, and the settings
//! the spatial plant cannot walk are refused with their field named.

// The shared placed walk is not used here.
#[allow(dead_code)]
mod common;

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Sagittal;
use pdac_sim::plant::spatial::{SpatialPush, SpatialSettings};
use pdac_sim::study::{
    self, Param, PushDirection, SpatialStudy, StudyConfig, StudyConfigError, StudyKind, StudyPlant,
    StudyResult,
};
use pdac_sim::walk::{Command, WalkOptions};
use pdac_sim::walk_spatial::{SpatialLateral, SpatialRobot, walk_spatial};

/// The lateral robot with the spatial robot's CIPM.
fn lateral_of(spatial: &SpatialRobot) -> Lateral {
    let mut lateral = Lateral::default();
    lateral.params.m_body = spatial.mass;
    lateral.params.Ixx_body = spatial.cipm.inertia;
    lateral.params.l0 = spatial.cipm.l0;
    lateral
}

/// A spatial study of `trials` trials of `steps` steps at a coarse dt.
fn small(kind: StudyKind, trials: usize, steps: usize) -> StudyConfig {
    StudyConfig {
        trials,
        seed: 11,
        steps,
        dt: 1e-3,
        ..StudyConfig::spatial(kind)
    }
}

fn run(spatial: &SpatialRobot, cfg: &StudyConfig) -> StudyResult {
    let lateral = lateral_of(spatial);
    let sp = SpatialStudy {
        spatial,
        lateral: &lateral,
    };
    study::run_spatial(&Sagittal::default(), &sp, cfg, || {}).expect("a spatial study runs")
}

#[test]
fn a_spatial_push_study_is_reproducible_and_its_shards_merge() {
    let spatial = common::robot("spatial.toml");
    let cfg = StudyConfig {
        push_direction: PushDirection::Lateral,
        ..small(StudyKind::Push, 2, 3)
    };
    let whole = run(&spatial, &cfg);
    assert_eq!(whole.jobs.len(), 2);
    for j in &whole.jobs {
        let names: Vec<Param> = j.params.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, [Param::Impulse, Param::Phase, Param::Step]);
        // A push in step 2 of 3 (the spatial window: 2 to steps − 2, at least 2).
        assert_eq!(j.params[2].1, 2.0);
        for o in [&j.paper, &j.exact] {
            assert!(o.steps <= 3);
            assert_eq!(o.survived, o.steps == 3 && o.fall.is_none(), "{o:?}");
        }
    }
    // The shards, walked apart and read back from their JSON, merge into the whole study.
    let parts: Vec<StudyResult> = (0..2)
        .map(|i| {
            let r = run(
                &spatial,
                &StudyConfig {
                    shard: (i, 2),
                    ..cfg
                },
            );
            StudyResult::from_json(&r.to_json()).expect("a shard reads back")
        })
        .collect();
    let merged = study::merge(&parts).expect("the shards merge");
    assert_eq!(merged, whole);
    assert_eq!(merged.to_json(), whole.to_json());
    let json = whole.to_json();
    assert_eq!(json["config"]["plant"], "spatial");
    assert_eq!(json["config"]["push_direction"], "lateral");
    let walked: Vec<u64> = json["steps_walked"]["paper"]
        .as_array()
        .expect("the steps walked")
        .iter()
        .map(|v| v.as_u64().unwrap_or(0))
        .collect();
    assert_eq!(walked.len(), 4);
    assert_eq!(walked.iter().sum::<u64>(), 2);
}

#[test]
fn model_error_and_sensing_run_on_the_spatial_plant() {
    let spatial = common::robot("spatial.toml");
    for (kind, expected) in [
        (
            StudyKind::ModelError,
            vec![
                Param::LegMass,
                Param::LegInertia,
                Param::TrunkMass,
                Param::TrunkCom,
                Param::TrunkInertia,
            ],
        ),
        (
            StudyKind::Sensing,
            vec![
                Param::EncoderNoise,
                Param::VelocityNoise,
                Param::Quantum,
                Param::AnkleBias,
                Param::NoiseSeed,
            ],
        ),
    ] {
        let r = run(&spatial, &small(kind, 1, 2));
        let j = &r.jobs[0];
        let names: Vec<Param> = j.params.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, expected, "{kind:?}");
        assert!(j.paper.steps <= 2 && j.exact.steps <= 2);
        // Neither a walk that could not start nor a plant that broke (a model error the
        // impact's match of the relabelled legs cannot take).
        for o in [&j.paper, &j.exact] {
            let fall = o.fall.as_ref().map(|f| f.to_string()).unwrap_or_default();
            assert!(
                !fall.starts_with("walk_error") && fall != "numerical_failure",
                "{kind:?}: {o:?}"
            );
        }
    }
    // The model error moves the plant's links and nothing else.
    let e = [(Param::TrunkMass, 0.1), (Param::LegMass, -0.1)];
    let tree = study::perturbed_tree(&spatial, &e);
    let mass = |t: &pdac_codegen::model::Robot, link: &str| {
        t.bodies
            .iter()
            .flat_map(|b| &b.parts)
            .find(|p| p.link == link)
            .map(|p| p.inertial.mass)
            .expect("the link")
    };
    assert!((mass(&tree, "trunk") - 1.1 * mass(&spatial.tree, "trunk")).abs() < 1e-12);
    for leg in ["stance_thigh", "swing_shank", "swing_foot"] {
        assert!((mass(&tree, leg) - 0.9 * mass(&spatial.tree, leg)).abs() < 1e-12);
    }
    assert_eq!(tree.joint_names(), spatial.tree.joint_names());
}

#[test]
fn a_lateral_push_moves_the_lateral_plane() {
    let spatial = common::robot("spatial.toml");
    let lateral = lateral_of(&spatial);
    let options = spatial.lateral_options();
    let cmd = Command {
        steps: 2,
        ..Command::default()
    };
    // The roll at the first contact and the steps walked, with a push `impulse` (N s) along
    // the stance frame's (x, y) at 30 % of step 1.
    let roll_at_contact = |impulse: [f64; 2]| {
        let settings = SpatialSettings {
            dt: 1e-3,
            push: (impulse != [0.0; 2]).then_some(SpatialPush {
                step: 1,
                phase: 0.3,
                impulse,
            }),
            ..SpatialSettings::default()
        };
        let w = walk_spatial(
            &Sagittal::default(),
            &spatial,
            Some(SpatialLateral {
                robot: &lateral,
                options: &options,
            }),
            &cmd,
            &WalkOptions::default(),
            settings,
            None,
            |_| {},
        )
        .expect("the walk starts");
        let lat = spatial.views.lateral_joint;
        let last = w
            .spatial_trace
            .iter()
            .rev()
            .find(|x| x.step == 1)
            .expect("step 1 recorded");
        (last.q[lat], last.qd[lat], w.steps.len())
    };
    let (roll, rate, steps) = roll_at_contact([0.0; 2]);
    assert!(steps >= 1, "the unpushed walk completes its first step");
    let (roll_l, rate_l, _) = roll_at_contact([0.0, 2.0]);
    let (roll_r, rate_r, _) = roll_at_contact([0.0, -2.0]);
    // Pushed one way or the other, the lateral angle moves apart at the contact, the rate
    // the most; each side of the unpushed.
    assert!(
        (rate_l - rate).abs() > 0.02 && (rate_r - rate).abs() > 0.02,
        "{rate} {rate_l} {rate_r}"
    );
    assert!(
        (rate_l - rate) * (rate_r - rate) < 0.0,
        "{rate} {rate_l} {rate_r}"
    );
    assert!(roll_l != roll && roll_r != roll);
}

#[test]
fn settings_the_spatial_plant_cannot_walk_are_refused() {
    use StudyConfigError as E;
    let spatial = StudyConfig::spatial(StudyKind::Push);
    assert_eq!(spatial.plant, StudyPlant::Spatial);
    assert_eq!(spatial.steps, study::SPATIAL_NOMINAL_STEPS);
    assert_eq!(spatial.check(), Ok(()));
    let refused = [
        (
            StudyConfig {
                push_direction: PushDirection::Lateral,
                ..StudyConfig::new(StudyKind::Push)
            },
            E::LateralOnPlanar,
            "push_direction: a lateral push needs the spatial plant",
        ),
        (
            StudyConfig {
                push_direction: PushDirection::Lateral,
                ..StudyConfig::spatial(StudyKind::Sensing)
            },
            E::NotPush("sensing"),
            "push_direction: only the push study pushes",
        ),
        (
            StudyConfig::spatial(StudyKind::Stability),
            E::SpatialStability,
            "plant: the stability study runs on the full plant only",
        ),
        (
            StudyConfig {
                steps: 9,
                ..spatial
            },
            E::SpatialSteps(9),
            "steps: the spatial plant's studies walk at most the 8 steps",
        ),
        (
            StudyConfig {
                map_n: 3,
                ..spatial
            },
            E::SpatialMap(3),
            "map_n: the spatial plant's studies have no map",
        ),
        (
            StudyConfig {
                design: true,
                ..spatial
            },
            E::SpatialDesign,
            "design: ",
        ),
    ];
    for (cfg, error, text) in refused {
        let e = cfg.check().unwrap_err();
        assert_eq!(e, error);
        assert!(e.to_string().starts_with(text), "{e}");
    }
    // run_spatial refuses the full plant's settings before it walks.
    let robot = common::robot("spatial.toml");
    let lateral = lateral_of(&robot);
    let sp = SpatialStudy {
        spatial: &robot,
        lateral: &lateral,
    };
    let e = study::run_spatial(
        &Sagittal::default(),
        &sp,
        &StudyConfig::new(StudyKind::Push),
        || {},
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("plant: run_spatial walks"), "{e}");
}

#[test]
fn the_command_line_names_the_flag_it_refuses() {
    let pdac = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_pdac"))
            .args(args)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .output()
            .expect("pdac runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let cases: [(&[&str], &str); 6] = [
        (
            &["study", "push", "--push-direction", "lateral"],
            "error: --push-direction: a lateral push needs the spatial plant",
        ),
        (
            &["study", "stability", "--plant", "spatial"],
            "error: --plant: the stability study runs on the full plant only",
        ),
        (
            &["study", "push", "--plant", "spatial", "--steps", "12"],
            "error: --steps: the spatial plant's studies walk at most the 8 steps",
        ),
        (
            &["study", "sensing", "--plant", "spatial", "--map-n", "3"],
            "error: --map-n: the spatial plant's studies have no map, got 3",
        ),
        (
            &["study", "push", "--plant", "spatial", "--shard", "2/2"],
            "error: --shard: expected i/n with 0 <= i < n, got '2/2'",
        ),
        (
            &["study", "push", "--plant", "planar"],
            "invalid value 'planar' for '--plant <PLANT>'",
        ),
    ];
    for (args, expected) in cases {
        let e = pdac(args);
        assert!(e.contains(expected), "{args:?}: {e}");
        assert!(!e.contains("Error {") && !e.contains("Config("), "{e}");
    }
}
