//! State-hash regression: a fixed run's every number, hashed bit by bit, against the hash the
//! learner gave before any optimisation of it. A faster learner must be the same learner: if a
//! change moves one bit of one prototype, of the noise, of a step's record or of a reach, the
//! hash changes and this test fails.
//!
//! The hashes were recorded once from the plain implementation (one pass over every prototype
//! per query, weights recomputed for every call) and are not to be re-recorded to make a change
//! pass: a change that is meant to alter results is a new parameter, off by default.

use goal_babbling::{GoalBabblingParams, Learner, PrototypeSite, StepRecord};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::{Eyes, PaperWorld};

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
/// space), reaching for 100 test targets, with and without the fine move, every `check_every`
/// movements; the hash of everything, and the final prototype count.
fn run(
    params: GoalBabblingParams,
    arm: &kinematics::Arm,
    seed: u64,
    movements: u64,
    check_every: u64,
) -> (u64, usize) {
    let setup = PaperWorld::new();
    let mut test_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e57);
    let goals: Vec<[f64; 4]> = (0..100)
        .filter_map(|_| setup.eyes.see(setup.work_space.sample(&mut test_rng)))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut learner = Learner::new(params, arm, &setup.eyes, &mut rng).unwrap();
    let mut h = Hash::new();
    for m in 0..=movements {
        if m % check_every == 0 {
            for &goal in &goals {
                for correct in [false, true] {
                    let r = learner
                        .reach_corrected(arm, &setup.eyes, goal, correct)
                        .unwrap();
                    h.floats(&r.gross);
                    h.maybe(r.gross_seen.as_ref().map(|s| &s[..]));
                    h.maybe(r.fine.as_deref());
                    h.word(u64::from(r.movements));
                }
            }
        }
        if m < movements {
            let r = learner
                .step(arm, &setup.eyes, &setup.work_space, &mut rng)
                .unwrap();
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
        (0x792a_af9c_d6f5_84a7, 218),
        "hash {hash:#018x}"
    );
}

#[test]
fn the_seven_joint_arm_is_unchanged() {
    let (params, arm) = seven_joint();
    let (hash, prototypes) = run(params, &arm, 101, 3000, 1500);
    assert_eq!(
        (hash, prototypes),
        (0xc3cf_44c6_c771_e3fd, 209),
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
        (0x4df3_ec69_040c_747a, 40),
        "hash {hash:#018x}"
    );
}

#[test]
fn the_weight_cutoff_is_unchanged() {
    // Recorded when the cutoff was added: its own numbers, pinned as the exact map's are.
    let mut params = GoalBabblingParams::five_joint_default();
    params.weight_cutoff = 1e-6;
    let arm = kinematics::Arm::paper_five_joint();
    let (hash, prototypes) = run(params, &arm, 100, 5000, 1000);
    assert_eq!(
        (hash, prototypes),
        (0x6bf4_44e1_5073_a3e4, 218),
        "hash {hash:#018x}"
    );
}
