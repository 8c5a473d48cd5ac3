//! State-hash regression: a fixed run's every number, hashed bit by bit, against the hash the
//! learner gave before any optimisation of it. A faster learner must be the same learner: if a
//! change moves one bit of one prototype, of the noise, of a step's record or of a reach, the
//! hash changes and this test fails.
//!
//! The hashes were recorded once from the plain implementation (one pass over every prototype
//! per query, weights recomputed for every call) and are not to be re-recorded to make a change
//! pass: a change that is meant to alter results is a new parameter, off by default. They were
//! re-recorded once, when the training targets moved from the learner's stream into the world's
//! own (ChaCha8 of the seed, stream 1) and in the same change the fine move became `theta +
//! (J dx)` rather than `J dx` added to `theta` term by term (the old learner with both changes
//! gives these hashes to the bit); the rule otherwise stands.

mod support;

use goal_babbling::{GoalBabblingParams, Learner, PrototypeSite, StepRecord};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::Eyes;
use world::{Corrections, ReachTrace};

/// FNV-1a over 64-bit words.
struct Hash(u64);

impl Hash {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(0x0100_0000_01b3);
    }

    fn floats(&mut self, xs: &[f64]) {
        self.word(xs.len() as u64);
        for x in xs {
            self.word(x.to_bits());
        }
    }

    fn maybe(&mut self, xs: Option<&[f64]>) {
        match xs {
            Some(xs) => {
                self.word(1);
                self.floats(xs);
            }
            None => self.word(0),
        }
    }

    fn record(&mut self, r: &StepRecord) {
        self.word(r.kind as u64);
        self.maybe(r.goal.as_ref().map(|g| &g[..]));
        self.floats(&r.posture);
        self.maybe(r.seen.as_ref().map(|s| &s[..]));
        self.maybe(
            r.weight
                .map(|w| [w.dir, w.eff, w.w])
                .as_ref()
                .map(|w| &w[..]),
        );
        self.maybe(r.error.as_ref().map(std::slice::from_ref));
        self.word(r.inserted as u64);
    }

    fn learner(&mut self, l: &Learner) {
        let map = l.map();
        self.word(map.len() as u64);
        for k in 0..map.len() {
            self.floats(&map.centre(k));
            self.floats(map.offset(k));
            self.floats(map.slope(k));
        }
        self.floats(l.noise().a());
        self.floats(l.noise().b());
        self.floats(&l.home_seen());
        let s = l.stats();
        for c in [
            s.movements,
            s.goal_movements,
            s.home_movements,
            s.learned,
            s.unseen,
            s.refused,
            s.lines,
            s.home_returns,
            s.inserted,
            s.unseen_targets,
        ] {
            self.word(c);
        }
    }
}

/// Runs `movements` steps from `seed` with `params` on `arm` (the paper's cameras and work
/// space; the learner's stream ChaCha8 of `seed`, the world's training targets from its target
/// stream), reaching for 100 test targets, with and without the fine move, every `check_every`
/// movements; the hash of everything, and the final prototype count.
fn run(
    params: GoalBabblingParams,
    arm: &kinematics::Arm,
    seed: u64,
    movements: u64,
    check_every: u64,
) -> (u64, usize) {
    let mut world = support::world_of(arm.clone(), seed);
    let goals: Vec<[f64; 4]> = support::test_targets(world.work_space(), seed, 100)
        .into_iter()
        .filter_map(|x| world.eyes().see(x))
        .collect();
    let mut learner = Learner::new(params, &mut world, ChaCha8Rng::seed_from_u64(seed)).unwrap();
    // The gross move alone, and the paper's reach: one fine move if the gross move was seen.
    let gross_only = Corrections {
        max: 0,
        ..Corrections::PAPER
    };
    let mut r = ReachTrace::default();
    let mut h = Hash::new();
    for m in 0..=movements {
        if m % check_every == 0 {
            for goal in &goals {
                for corrections in [&gross_only, &Corrections::PAPER] {
                    learner
                        .reach_corrected(&mut world, goal, corrections, &mut r)
                        .unwrap();
                    h.floats(r.posture(0));
                    h.maybe(r.seen(0).as_ref().map(|s| &s[..]));
                    h.maybe((r.steps() > 1).then(|| r.posture(1)));
                    h.word(r.steps() as u64);
                }
            }
        }
        if m < movements {
            let r = learner.step(&mut world).unwrap();
            h.record(&r);
        }
    }
    h.learner(&learner);
    (h.0, learner.map().len())
}

/// The shipped parameters, every prototype weighed (no cutoff): the exact map.
fn exact() -> GoalBabblingParams {
    GoalBabblingParams {
        weight_cutoff: 0.0,
        ..GoalBabblingParams::five_joint_default()
    }
}

fn seven_joint() -> (GoalBabblingParams, kinematics::Arm) {
    // The baselines suite's 7-joint body: the same total length, six links; the 5-joint home's
    // yaw and shoulder and its total bend spread over the other five pitch joints.
    let arm = kinematics::Arm::new(kinematics::YawPitchDescription {
        base_height: 0.30,
        link_lengths: vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
        joint_limits: None,
    })
    .unwrap();
    let mut params = exact();
    params.q_home = vec![0.0, 0.6, -0.54, -0.54, -0.54, -0.54, -0.54];
    (params, arm)
}

#[test]
fn the_paper_setup_seed_100_is_unchanged() {
    let arm = kinematics::Arm::paper_five_joint();
    let (hash, prototypes) = run(exact(), &arm, 100, 5000, 1000);
    assert_eq!(
        (hash, prototypes),
        (0x6f6b_b5a1_df8f_6c48, 262),
        "hash {hash:#018x}"
    );
}

#[test]
fn the_seven_joint_arm_is_unchanged() {
    let (params, arm) = seven_joint();
    let (hash, prototypes) = run(params, &arm, 101, 3000, 1500);
    assert_eq!(
        (hash, prototypes),
        (0xcc3c_1763_8e29_777a, 213),
        "hash {hash:#018x}"
    );
}

#[test]
fn goal_sites_and_a_full_map_are_unchanged() {
    let mut params = exact();
    params.prototype_site = PrototypeSite::Goal;
    params.max_prototypes = 40;
    let arm = kinematics::Arm::paper_five_joint();
    let (hash, prototypes) = run(params, &arm, 102, 1500, 500);
    assert_eq!(
        (hash, prototypes),
        (0xf3e4_39cd_b856_bfcd, 40),
        "hash {hash:#018x}"
    );
}

#[test]
fn the_weight_cutoff_is_unchanged() {
    // The cutoff map's own numbers, pinned as the exact map's are.
    let mut params = GoalBabblingParams::five_joint_default();
    params.weight_cutoff = 1e-6;
    let arm = kinematics::Arm::paper_five_joint();
    let (hash, prototypes) = run(params, &arm, 100, 5000, 1000);
    assert_eq!(
        (hash, prototypes),
        (0xd701_b6a7_8a72_043b, 262),
        "hash {hash:#018x}"
    );
}
