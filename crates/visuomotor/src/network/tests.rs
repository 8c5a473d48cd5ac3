use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use glam::DVec3;
use kinematics::{HomePostures, PostureSampler};
use simulated_world::{Eyes, PaperWorld, SimWorld, WorkSpace, images_of_targets};
use stereo_vision::{CameraDescription, StereoDescription, StereoPair};
use world::{Corrections, ReachTrace};

use super::{Init, Skip, TrialRecord};
use crate::{Adapt, Eq5Reading, Exploration, LearningParams, Neighbourhood, Probe, Remedies, Rule};

/// The simulated world of the tests.
type Sim = SimWorld<kinematics::Arm, StereoPair>;

/// The paper's world and map, for the tests.
#[derive(Clone)]
struct PaperSetup {
    arm: kinematics::Arm,
    eyes: StereoPair,
    work_space: WorkSpace,
    postures: PostureSampler,
    lattice: som_lattice::Lattice,
}

impl PaperSetup {
    fn new() -> Self {
        let PaperWorld {
            arm,
            eyes,
            work_space,
        } = PaperWorld::new();
        let map = crate::PaperMap::new();
        Self {
            arm,
            eyes,
            work_space,
            postures: map.postures,
            lattice: map.lattice,
        }
    }

    /// A fresh map: its `w` the images of targets drawn from `rng`, then [`super::Network::random`].
    fn network(&self, params: LearningParams, rng: &mut ChaCha8Rng) -> super::Network {
        network(
            &self.eyes,
            &self.work_space,
            &self.postures,
            &self.lattice,
            self.arm.joint_count(),
            params,
            rng,
        )
    }

    fn world(&self) -> Sim {
        world(&self.arm, &self.eyes, &self.work_space)
    }
}

fn world(arm: &kinematics::Arm, eyes: &StereoPair, ws: &WorkSpace) -> Sim {
    SimWorld::new(arm.clone(), eyes.clone(), *ws, ChaCha8Rng::seed_from_u64(0))
}

fn network(
    eyes: &StereoPair,
    ws: &WorkSpace,
    postures: &PostureSampler,
    lattice: &som_lattice::Lattice,
    joints: usize,
    params: LearningParams,
    rng: &mut ChaCha8Rng,
) -> super::Network {
    let images = images_of_targets(eyes, ws, lattice.len(), rng).unwrap();
    let init = Init {
        images: &images,
        image_scale: eyes.image_scale(),
        postures,
    };
    super::Network::random(
        crate::LatticeTopology::new(lattice.clone()),
        joints,
        params,
        init,
        rng,
    )
    .unwrap()
}

/// A learning trial for the target at `x`.
fn learn(
    net: &mut super::Network,
    sim: &mut Sim,
    x: DVec3,
    rec: &mut TrialRecord,
) -> Result<(), Skip> {
    let u = sim.eyes().see(x);
    net.learn(sim, u, rec).unwrap()
}

/// `a` and `b` learn the same `trials` targets drawn from `rng` in `sim`: every trial's outcome
/// and record the same, and then every number of the two maps the same to the bit (`case`
/// names the comparison).
fn assert_in_lockstep(
    (a, b): (&mut super::Network, &mut super::Network),
    sim: &mut Sim,
    work_space: &WorkSpace,
    rng: &mut ChaCha8Rng,
    trials: u64,
    case: &str,
) {
    let (mut rec_a, mut rec_b) = (TrialRecord::default(), TrialRecord::default());
    for t in 0..trials {
        let x = work_space.sample(rng);
        let outcome_a = learn(a, sim, x, &mut rec_a);
        let outcome_b = learn(b, sim, x, &mut rec_b);
        assert_eq!(
            (outcome_a, &rec_a),
            (outcome_b, &rec_b),
            "{case}, trial {t}"
        );
    }
    let bits = |n: &super::Network| n.numbers().map(f64::to_bits).collect::<Vec<_>>();
    assert_eq!(bits(a), bits(b), "{case}");
}

/// The paper's reach (one fine move, learning off) for the target at `x`: the winner, unless
/// the target is unseen.
fn reach(net: &super::Network, sim: &mut Sim, x: DVec3, out: &mut ReachTrace) -> Option<usize> {
    let u = sim.eyes().see(x)?;
    net.reach_corrected(sim, &u, &Corrections::PAPER, out)
        .unwrap();
    out.winner
}

/// [`super::Network::learn`] (the fused pass) against `learn_reference` (the plain update) over
/// whole seeded runs on the paper's setup: the same outcome, record, counters and every bit of
/// the state after every trial. `t_max` is short so that the runs reach the narrow
/// neighbourhoods (tiny and subnormal `h`) whose neurons the fused pass skips.
#[test]
fn fused_trial_is_the_reference_trial_to_the_bit() {
    let setup = PaperSetup::new();
    let mut cases = Vec::new();
    for rule in [Rule::New, Rule::Old] {
        for neighbourhood in [
            Neighbourhood::Exact,
            Neighbourhood::Truncated { cutoff: 1e-3 },
        ] {
            for share_a in [true, false] {
                cases.push((rule, Eq5Reading::Derived, neighbourhood, share_a));
            }
        }
    }
    let mut cases: Vec<_> = cases.into_iter().map(|c| (c, None)).collect();
    for eq5 in [Eq5Reading::Printed, Eq5Reading::Full] {
        cases.push(((Rule::New, eq5, Neighbourhood::Exact, true), None));
    }
    // Each remedy on its own (switching off mid-run where it has a schedule), then all at once.
    let exploration = Exploration {
        from: 0,
        sigma: 0.03,
        until: 1200,
        sigma_final: None,
    };
    let remedies = [
        Remedies {
            seed: 5,
            exploration: Some(exploration),
            ..Remedies::default()
        },
        Remedies {
            seed: 6,
            exploration: Some(Exploration {
                from: 300,
                sigma_final: Some(0.003),
                ..exploration
            }),
            ..Remedies::default()
        },
        Remedies {
            seed: 7,
            probe: Some(Probe {
                from: 0,
                sigma: 0.03,
                until: Some(2000),
            }),
            ..Remedies::default()
        },
        Remedies {
            probe: Some(Probe {
                from: 0,
                sigma: 0.0,
                until: None,
            }),
            ..Remedies::default()
        },
        Remedies {
            step: Some(0.5),
            ..Remedies::default()
        },
        Remedies {
            max_fine_move: Some(0.05),
            ..Remedies::default()
        },
        Remedies {
            seed: 10,
            exploration: Some(exploration),
            damping: Some(0.01),
            ..Remedies::default()
        },
        Remedies {
            seed: 8,
            exploration: Some(exploration),
            probe: Some(Probe {
                from: 0,
                sigma: 0.02,
                until: None,
            }),
            step: Some(0.7),
            damping: Some(0.01),
            max_fine_move: Some(0.1),
            whiten: true,
            adapt: None,
        },
        Remedies {
            whiten: true,
            ..Remedies::default()
        },
        Remedies {
            seed: 12,
            exploration: Some(exploration),
            damping: Some(0.01),
            max_fine_move: Some(0.3),
            whiten: true,
            ..Remedies::default()
        },
    ];
    for r in remedies {
        cases.push((
            (Rule::New, Eq5Reading::Derived, Neighbourhood::Exact, true),
            Some(r),
        ));
    }
    cases.push((
        (
            Rule::Old,
            Eq5Reading::Derived,
            Neighbourhood::Truncated { cutoff: 1e-3 },
            false,
        ),
        Some(Remedies {
            seed: 9,
            exploration: Some(exploration),
            probe: Some(Probe {
                from: 0,
                sigma: 0.03,
                until: None,
            }),
            ..Remedies::default()
        }),
    ));
    for (seed, ((rule, eq5, neighbourhood, share_a), remedies)) in (1..).zip(cases) {
        let case = format!("{rule:?} {eq5:?} {neighbourhood:?} share_a {share_a} {remedies:?}");
        let params = LearningParams {
            rule,
            eq5,
            neighbourhood,
            share_a,
            t_max: 1500.0,
            remedies,
            ..LearningParams::paper_default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let net = setup.network(params, &mut rng);
        same_to_the_bit(
            &setup.arm,
            &setup.eyes,
            &setup.work_space,
            net,
            rng,
            2500,
            &case,
        );
    }
}

/// The same on an arm with joint limits (the shipped Panda), where the clamps are exercised: the
/// reference must clamp every executed posture and `theta*`, and learn eq. (3) from the executed
/// move, as [`super::Network::learn`] does.
#[test]
fn fused_trial_is_the_reference_trial_to_the_bit_on_a_limited_arm() {
    let (arm, eyes, ws, postures) = panda();
    let remedies = Remedies {
        seed: 12,
        exploration: Some(Exploration {
            from: 0,
            sigma: 0.05,
            until: 1200,
            sigma_final: None,
        }),
        probe: Some(Probe {
            from: 0,
            sigma: 0.05,
            until: None,
        }),
        damping: Some(0.01),
        max_fine_move: Some(0.3),
        ..Remedies::default()
    };
    let mut clamped = 0;
    for (seed, rule, remedies) in [
        (21, Rule::New, None),
        (22, Rule::Old, None),
        (23, Rule::New, Some(remedies.clone())),
        (24, Rule::Old, Some(remedies)),
    ] {
        let case = format!("Panda {rule:?} {remedies:?}");
        let params = LearningParams {
            rule,
            t_max: 1500.0,
            remedies,
            ..LearningParams::paper_default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lattice = som_lattice::Lattice::new(&[7, 12, 4]).unwrap();
        let net = network(
            &eyes,
            &ws,
            &postures,
            &lattice,
            arm.joint_count(),
            params,
            &mut rng,
        );
        clamped += same_to_the_bit(&arm, &eyes, &ws, net, rng, 2000, &case);
    }
    // The limits are in force on these runs, so a reference that dropped a clamp would differ.
    assert!(clamped > 100, "only {clamped} trials were clamped");
}

/// The shipped Panda (`configs/robots/panda.urdf`, base to the hand's TCP) with the cameras,
/// work space and initial postures of `configs/panda.toml`.
fn panda() -> (kinematics::Arm, StereoPair, WorkSpace, PostureSampler) {
    let urdf = include_str!("../../../../configs/robots/panda.urdf");
    let chain = kinematics::urdf::chain_from_urdf(urdf, "panda_link0", "panda_hand_tcp").unwrap();
    let arm = kinematics::Arm::new(chain).unwrap();
    let camera = |y: f64| CameraDescription {
        position: [1.6, y, 0.85],
        look_at: [0.475, 0.0, 0.2],
        up: [0.0, 0.0, 1.0],
        focal_length: 1.0,
        retina_half_size: Some([0.6, 0.6]),
    };
    let eyes = StereoPair::from_description(&StereoDescription {
        left: camera(-0.45),
        right: camera(0.45),
        retina: None,
    })
    .unwrap();
    let ws = WorkSpace::new([0.30, -0.30, 0.10], [0.65, 0.30, 0.30]).unwrap();
    let home = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let limits = arm.joint_limits().unwrap().to_vec();
    let postures = PostureSampler::Home(HomePostures::new(home, 0.3, limits).unwrap());
    (arm, eyes, ws, postures)
}

/// Runs `trials` trials of `net` by [`super::Network::learn`] and of its clone by
/// `learn_reference` on the same targets, and holds them equal after every trial: the outcome,
/// the record, the counters and every bit of the state. Returns the trials a clamp cut.
fn same_to_the_bit(
    arm: &kinematics::Arm,
    eyes: &StereoPair,
    ws: &WorkSpace,
    mut fused: super::Network,
    mut rng: ChaCha8Rng,
    trials: u64,
    case: &str,
) -> usize {
    let mut reference = fused.clone();
    let (mut rec_f, mut rec_r) = (TrialRecord::default(), TrialRecord::default());
    let mut clamped = 0;
    let (mut sim_f, mut sim_r) = (world(arm, eyes, ws), world(arm, eyes, ws));
    for t in 0..trials {
        let x = ws.sample(&mut rng);
        let u = eyes.see(x);
        let outcome = fused.learn(&mut sim_f, u, &mut rec_f).unwrap();
        let expected = reference.learn_reference(&mut sim_r, u, &mut rec_r);
        assert_eq!(outcome, expected, "{case}, trial {t}");
        assert_eq!(rec_f, rec_r, "{case}, trial {t}");
        assert_eq!(fused.stats, reference.stats, "{case}, trial {t}");
        assert_eq!(fused.adaptation, reference.adaptation, "{case}, trial {t}");
        let differs = fused
            .numbers()
            .zip(reference.numbers())
            .position(|(a, b)| a.to_bits() != b.to_bits());
        assert_eq!(
            differs, None,
            "{case}, trial {t}: the first number that differs"
        );
        clamped += usize::from(outcome.is_ok() && rec_f.clamped);
    }
    assert!(fused.stats.trials == trials && fused.is_finite(), "{case}");
    clamped
}

/// An adaptation detector tuned to fire often on an unchanging world, so that a short run has
/// many episodes, eyes episodes among them.
fn touchy() -> Adapt {
    Adapt {
        from: 300,
        fast: 5.0,
        baseline_fall: 50.0,
        baseline_rise: 100.0,
        fire: 1.3,
        calm: 1.05,
        eyes: 1.02,
        reopen_at: 200,
        reopen_inputs_at: 300,
        hold: 30,
        anneal: 20,
    }
}

/// Trials in adaptation episodes follow the plain reference too (every bit, the detector's
/// state included), with shared and unshared `A`, with the box pass's truncation and with
/// whitening; and the runs do have episodes, eyes episodes among them.
#[test]
fn adaptation_episodes_are_the_reference_trial_to_the_bit() {
    let setup = PaperSetup::new();
    let cases = [
        (true, Neighbourhood::Exact, false),
        (false, Neighbourhood::Exact, false),
        (true, Neighbourhood::Truncated { cutoff: 1e-3 }, false),
        (true, Neighbourhood::Exact, true),
    ];
    for (seed, (share_a, neighbourhood, whiten)) in (60..).zip(cases) {
        let params = LearningParams {
            share_a,
            neighbourhood,
            t_max: 1500.0,
            remedies: Some(Remedies {
                whiten,
                adapt: Some(touchy()),
                ..Remedies::default()
            }),
            ..LearningParams::paper_default()
        };
        let case = format!("adapt: share_a {share_a} {neighbourhood:?} whiten {whiten}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let net = setup.network(params, &mut rng);
        let (mut counted, mut count_rng) = (net.clone(), rng.clone());
        same_to_the_bit(
            &setup.arm,
            &setup.eyes,
            &setup.work_space,
            net,
            rng,
            2500,
            &case,
        );
        let mut sim = world(&setup.arm, &setup.eyes, &setup.work_space);
        let mut rec = TrialRecord::default();
        let mut eyes = 0;
        for _ in 0..2500 {
            let u = setup.eyes.see(setup.work_space.sample(&mut count_rng));
            let _skipped = counted.learn(&mut sim, u, &mut rec).unwrap();
            eyes += usize::from(
                counted
                    .adaptation
                    .and_then(|a| a.episode)
                    .is_some_and(|e| e.eyes),
            );
        }
        let state = counted.adaptation.expect("the detector observed");
        assert!(
            state.episodes >= 3 && state.episode_trials >= 100,
            "{case}: {state:?}"
        );
        assert!(eyes > 0, "{case}: no eyes episode");
    }
}

/// The same on lattices of one, two and four axes (the box pass's general path; the paper's
/// three axes take a path of their own), with as many neurons as the paper's.
#[test]
fn fused_trial_on_other_lattices_is_the_reference_trial_to_the_bit() {
    for (seed, shape) in (40..).zip([&[336][..], &[12, 28], &[4, 7, 3, 4]]) {
        for neighbourhood in [
            Neighbourhood::Exact,
            Neighbourhood::Truncated { cutoff: 1e-3 },
        ] {
            let setup = PaperSetup {
                lattice: som_lattice::Lattice::new(shape).unwrap(),
                ..PaperSetup::new()
            };
            let params = LearningParams {
                neighbourhood,
                t_max: 1500.0,
                ..LearningParams::paper_default()
            };
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let net = setup.network(params, &mut rng);
            let case = format!("{shape:?} {neighbourhood:?}");
            same_to_the_bit(
                &setup.arm,
                &setup.eyes,
                &setup.work_space,
                net,
                rng,
                2500,
                &case,
            );
        }
    }
}

/// The same with six joints (the UR5's count; a path of its own in the fused pass).
#[test]
fn fused_trial_with_six_joints_is_the_reference_trial_to_the_bit() {
    let arm = kinematics::Arm::new(kinematics::YawPitchDescription {
        base_height: 0.3,
        link_lengths: vec![0.18; 5],
        joint_limits: None,
    })
    .unwrap();
    let setup = PaperSetup {
        arm,
        ..PaperSetup::new()
    };
    for (seed, neighbourhood) in [
        (50, Neighbourhood::Exact),
        (51, Neighbourhood::Truncated { cutoff: 1e-3 }),
    ] {
        let params = LearningParams {
            neighbourhood,
            t_max: 1500.0,
            ..LearningParams::paper_default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let net = setup.network(params, &mut rng);
        let case = format!("6 joints {neighbourhood:?}");
        same_to_the_bit(
            &setup.arm,
            &setup.eyes,
            &setup.work_space,
            net,
            rng,
            2500,
            &case,
        );
    }
}

/// A map saved mid-run with remedies on resumes with exactly the noise it would have drawn (the
/// noise of trial `t` depends only on the remedies' seed and `t`); without remedies nothing new
/// is written.
#[test]
fn a_saved_map_with_remedies_resumes_to_the_bit() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let plain = setup.network(LearningParams::paper_default(), &mut rng);
    let json = plain.to_json();
    assert!(
        !json.contains("remedies") && !json.contains("probe"),
        "{}",
        &json[..300]
    );
    let params = LearningParams {
        remedies: Some(Remedies {
            seed: 4,
            exploration: Some(Exploration {
                from: 0,
                sigma: 0.03,
                until: 400,
                sigma_final: None,
            }),
            probe: Some(Probe {
                from: 0,
                sigma: 0.03,
                until: None,
            }),
            ..Remedies::default()
        }),
        ..LearningParams::paper_default()
    };
    let mut net = setup.network(params, &mut rng);
    let mut rec = TrialRecord::default();
    for _ in 0..300 {
        let x = setup.work_space.sample(&mut rng);
        let _ = learn(&mut net, &mut sim, x, &mut rec);
    }
    assert!(net.stats.probe_moves > 250, "{:?}", net.stats);
    assert!(rec.probed && rec.theta_probe.len() == 5);
    let mut back = super::Network::from_json(&net.to_json()).unwrap();
    assert_eq!(back.stats, net.stats);
    let ws = setup.work_space;
    assert_in_lockstep(
        (&mut net, &mut back),
        &mut sim,
        &ws,
        &mut rng,
        200,
        "resumed",
    );
}

/// A remedy table with every switch off, or not yet on by its schedule, is the paper's trial to
/// the bit: the same outcome, record, counters and state as no table at all.
#[test]
fn remedies_off_are_the_paper_trial_to_the_bit() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let off = [
        Remedies {
            seed: 5,
            ..Remedies::default()
        },
        Remedies {
            exploration: Some(Exploration {
                sigma: 0.03,
                from: 500,
                until: 600,
                sigma_final: None,
            }),
            probe: Some(Probe {
                sigma: 0.03,
                from: 500,
                until: None,
            }),
            ..Remedies::default()
        },
    ];
    for remedies in off {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut paper = setup.network(LearningParams::paper_default(), &mut rng);
        let mut other = paper.clone();
        other.params.remedies = Some(remedies.clone());
        let case = format!("{remedies:?}");
        let (ws, both) = (setup.work_space, (&mut paper, &mut other));
        assert_in_lockstep(both, &mut sim, &ws, &mut rng, 500, &case);
        assert_eq!(paper.stats, other.stats);
    }
}

/// A map learning with whitening keeps its transform in the map file and resumes to the bit;
/// a file whose transform and params disagree is refused, naming the field.
#[test]
fn a_whitened_map_saves_and_resumes_to_the_bit() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let params = LearningParams {
        remedies: Some(Remedies {
            whiten: true,
            ..Remedies::default()
        }),
        ..LearningParams::paper_default()
    };
    let mut net = setup.network(params, &mut rng);
    assert!(net.whitening().is_some());
    let mut rec = TrialRecord::default();
    for _ in 0..300 {
        let x = setup.work_space.sample(&mut rng);
        let _ = learn(&mut net, &mut sim, x, &mut rec);
    }
    let json = net.to_json();
    assert!(json.contains(r#""whiten":true"#) && json.contains(r#""whitening":{"matrix":"#));
    let mut back = super::Network::from_json(&json).unwrap();
    assert_eq!(back.whitening(), net.whitening());
    let ws = setup.work_space;
    assert_in_lockstep(
        (&mut net, &mut back),
        &mut sim,
        &ws,
        &mut rng,
        200,
        "resumed",
    );

    let mut file = net.to_map_file();
    file.whitening = None;
    let e = super::Network::from_map_file(file).unwrap_err().to_string();
    assert!(e.contains("whitening"), "{e}");
    let mut file = net.to_map_file();
    file.params.remedies = None;
    let e = super::Network::from_map_file(file).unwrap_err().to_string();
    assert!(e.contains("whitening"), "{e}");
}

/// Re-expressing a map in other coordinates (whitening switched on or off by `set_params`, a
/// new transform by `rewhiten`) keeps every move it makes: the same winner gives the same
/// gross and fine postures, up to rounding.
#[test]
fn re_expressing_a_map_keeps_its_moves() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let raw = LearningParams::paper_default();
    let mut net = setup.network(raw.clone(), &mut rng);
    let mut rec = TrialRecord::default();
    for _ in 0..2000 {
        let x = setup.work_space.sample(&mut rng);
        let _ = learn(&mut net, &mut sim, x, &mut rec);
    }
    let white = LearningParams {
        remedies: Some(Remedies {
            whiten: true,
            ..Remedies::default()
        }),
        ..raw.clone()
    };
    let mut whitened = net.clone();
    whitened.set_params(white).unwrap();
    let images: Vec<[f64; 4]> = (0..40)
        .map(|k| {
            let x = setup.work_space.sample(&mut rng);
            let u = setup.eyes.see(x).unwrap();
            [u[0], u[1] + 0.01 * f64::from(k % 3), u[2], u[3]]
        })
        .collect();
    let mut rewhitened = whitened.clone();
    rewhitened
        .rewhiten(crate::Whitening::estimate(&images, [12.0, 7.0, 4.0]).unwrap())
        .unwrap();
    let mut back = whitened.clone();
    back.set_params(raw).unwrap();
    assert!(back.whitening().is_none());
    assert!(
        net.clone()
            .rewhiten(crate::Whitening::estimate(&images, [12.0, 7.0, 4.0]).unwrap())
            .is_err()
    );
    let (mut r0, mut r1) = (ReachTrace::default(), ReachTrace::default());
    let mut same = 0;
    for _ in 0..300 {
        let x = setup.work_space.sample(&mut rng);
        for other in [&whitened, &rewhitened, &back] {
            let a = reach(&net, &mut sim, x, &mut r0);
            let b = reach(other, &mut sim, x, &mut r1);
            if a.is_none() || a != b || r0.seen(0).is_none() || r1.seen(0).is_none() {
                continue;
            }
            same += 1;
            let (p, q) = (r0.final_posture(), r1.final_posture());
            for (p, q) in p.iter().zip(q) {
                assert!((p - q).abs() < 1e-9, "{p:?} vs {q:?}");
            }
        }
    }
    assert!(same > 300, "{same} reaches with the same winner");
}

/// A trial with a wide neighbourhood leaves the winner index behind `w`; the searches then scan
/// `w` and find the same winners, and bringing the index up to date changes no reach.
#[test]
fn a_lagging_winner_index_finds_the_same_winners() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut net = setup.network(LearningParams::paper_default(), &mut rng);
    assert!(!net.winner_index_lags());
    let mut rec = TrialRecord::default();
    while learn(
        &mut net,
        &mut sim,
        setup.work_space.sample(&mut rng),
        &mut rec,
    )
    .is_err()
    {}
    assert!(
        net.winner_index_lags(),
        "the first trials move every neuron"
    );
    let mut synced = net.clone();
    synced.sync_winner_index();
    assert!(!synced.winner_index_lags());
    let (mut a, mut b) = (ReachTrace::default(), ReachTrace::default());
    for _ in 0..200 {
        let x = setup.work_space.sample(&mut rng);
        let u = setup.eyes.see(x);
        if let Some(u) = u {
            assert_eq!(net.winner(&u), som_lattice::winner(net.ws(), &u));
            assert_eq!(synced.winner(&u), net.winner(&u));
        }
        assert_eq!(
            reach(&net, &mut sim, x, &mut a),
            reach(&synced, &mut sim, x, &mut b)
        );
        assert_eq!(a.final_posture(), b.final_posture());
    }
}

/// A map saved in the middle of an adaptation episode resumes it: the same detector state, the
/// same moves and every bit the same afterwards; a map without the remedy writes no detector.
#[test]
fn an_adapting_map_saves_and_resumes_to_the_bit() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let params = LearningParams {
        t_max: 1500.0,
        remedies: Some(Remedies {
            adapt: Some(touchy()),
            ..Remedies::default()
        }),
        ..LearningParams::paper_default()
    };
    let mut net = setup.network(params, &mut rng);
    assert!(!net.to_json().contains("adaptation"));
    let mut rec = TrialRecord::default();
    let mut trials = 0;
    while trials < 400 || net.adaptation.and_then(|a| a.episode).is_none() {
        let x = setup.work_space.sample(&mut rng);
        let _ = learn(&mut net, &mut sim, x, &mut rec);
        trials += 1;
        assert!(trials < 3000, "no episode to save in the middle of");
    }
    let json = net.to_json();
    assert!(json.contains(r#""adaptation":{"#) && json.contains(r#""episode":{"#));
    let mut back = super::Network::from_json(&json).unwrap();
    assert_eq!(back.adaptation, net.adaptation);
    let ws = setup.work_space;
    assert_in_lockstep(
        (&mut net, &mut back),
        &mut sim,
        &ws,
        &mut rng,
        300,
        "resumed",
    );
    assert_eq!(back.adaptation, net.adaptation);
}

/// A detector switched on for a map trained without it starts cold, seeded by one trial's
/// misses: it must first see a calm ratio, so an unchanging world starts no episode, on every
/// one of many cold starts.
#[test]
fn a_detector_switched_on_late_does_not_fire_on_its_cold_start() {
    let setup = PaperSetup::new();
    let mut sim = setup.world();
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let plain = LearningParams {
        t_max: 1500.0,
        ..LearningParams::paper_default()
    };
    let mut trained = setup.network(plain.clone(), &mut rng);
    let mut rec = TrialRecord::default();
    for _ in 0..2000 {
        let x = setup.work_space.sample(&mut rng);
        let _ = learn(&mut trained, &mut sim, x, &mut rec);
    }
    // The detector of configs/adaptive-5dof.toml, free to fire at once.
    let detector = Adapt {
        from: 0,
        fast: 50.0,
        baseline_fall: 200.0,
        baseline_rise: 2000.0,
        fire: 2.0,
        calm: 1.3,
        eyes: 1.2,
        reopen_at: 1000,
        reopen_inputs_at: 2000,
        hold: 1000,
        anneal: 1,
    };
    trained
        .set_params(LearningParams {
            remedies: Some(Remedies {
                adapt: Some(detector),
                ..Remedies::default()
            }),
            ..plain
        })
        .unwrap();
    for start in 0..20 {
        let mut net = trained.clone();
        for _ in 0..100 {
            let x = setup.work_space.sample(&mut rng);
            let _ = learn(&mut net, &mut sim, x, &mut rec);
        }
        let state = net.adaptation.expect("the detector observed");
        assert_eq!(state.episodes, 0, "cold start {start}: {state:?}");
    }
}
