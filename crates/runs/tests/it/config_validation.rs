//! Every field of a config is validated: each bad value below is rejected with an error that
//! names the file, the field and what is accepted; unknown names get the nearest valid one.

use std::path::Path;

use runs::config::Config;

use super::common;
use toml::Value;

const FILE: &str = "hand-written.toml";

/// Sets `path` (dotted, `[i]` for array items) in `t`, or removes it when `value` is None.
fn edit(t: &mut toml::Table, path: &str, value: Option<Value>) {
    let keys: Vec<&str> = path.split('.').collect();
    let mut table = t;
    for k in &keys[..keys.len() - 1] {
        table = table
            .entry(k.to_string())
            .or_insert_with(|| Value::Table(toml::Table::new()))
            .as_table_mut()
            .unwrap_or_else(|| panic!("{k} is not a table"));
    }
    let last = keys[keys.len() - 1];
    if let Some((name, index)) = last.strip_suffix(']').and_then(|l| l.split_once('[')) {
        let i: usize = index.parse().unwrap();
        let array = table[name].as_array_mut().unwrap();
        array[i] = value.expect("array items are replaced, not removed");
    } else {
        match value {
            Some(v) => {
                table.insert(last.into(), v);
            }
            None => {
                table.remove(last);
            }
        }
    }
}

fn floats(xs: &[f64]) -> Value {
    Value::Array(xs.iter().map(|&x| Value::Float(x)).collect())
}

fn check(base: &str, edits: &[(&str, Option<Value>)]) -> Result<(), String> {
    let mut t = common::config_table(base);
    for (path, v) in edits {
        edit(&mut t, path, v.clone());
    }
    let text = toml::to_string(&t).unwrap();
    Config::parse(&text, Path::new(FILE))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// The error must start with the file and contain every `want`.
fn rejected(base: &str, edits: &[(&str, Option<Value>)], want: &[&str]) -> String {
    let e = match check(base, edits) {
        Ok(()) => panic!("{edits:?} was accepted"),
        Err(e) => e,
    };
    assert!(e.starts_with(FILE), "the error must name the file: {e}");
    for w in want {
        assert!(e.contains(w), "{edits:?}: expected {w:?} in: {e}");
    }
    e
}

fn f(x: f64) -> Option<Value> {
    Some(Value::Float(x))
}
fn i(x: i64) -> Option<Value> {
    Some(Value::Integer(x))
}
fn s(x: &str) -> Option<Value> {
    Some(Value::String(x.into()))
}

#[test]
fn the_repository_configs_are_valid() {
    for name in common::reproduce_configs() {
        let text = common::config_text(&name);
        if name == "goal-babbling-5dof.toml" {
            continue; // not a setup: the baselines suite's own file, tested there
        }
        Config::parse(&text, &common::root().join("configs").join(&name))
            .unwrap_or_else(|e| panic!("{e}"));
    }
}

/// `redundant-5dof.toml` is the libraries' `PaperWorld`, `PaperMap` and
/// `LearningParams::paper_default()`: the examples, tests and doc examples of the crates run the
/// configured experiment.
#[test]
fn the_paper_config_is_the_libraries_paper_setup() {
    let name = "redundant-5dof.toml";
    let setup = Config::parse(&common::config_text(name), Path::new(name)).unwrap();
    let c = setup.config;
    let paper = simulated_world::PaperWorld::new();
    let map = visuomotor::PaperMap::new();
    assert_eq!(setup.arm.description(), paper.arm.description());
    assert_eq!(c.cameras, paper.eyes.description());
    assert_eq!(c.work_space, paper.work_space);
    // Yaw +-pi/3 to the last bit, and the shoulder and bend intervals.
    assert_eq!(setup.postures, map.postures);
    assert_eq!(c.lattice.shape, map.lattice.shape());
    assert_eq!(c.learning, visuomotor::LearningParams::paper_default());
}

/// The tool and drift configs are the paper's setup plus their own table: nothing else may drift
/// apart from `redundant-5dof.toml` when one of them is edited.
#[test]
fn the_perturbation_configs_share_the_paper_setup() {
    let load = |name: &str| Config::parse(&common::config_text(name), Path::new(name)).unwrap();
    let base = load("redundant-5dof.toml").config;
    for name in ["tool-pickup.toml", "camera-drift.toml", "base-drift.toml"] {
        let c = load(name).config;
        assert_eq!(c.arm, base.arm, "{name}: arm");
        assert_eq!(c.postures, base.postures, "{name}: postures");
        assert_eq!(c.cameras, base.cameras, "{name}: cameras");
        assert_eq!(c.work_space, base.work_space, "{name}: work_space");
        assert_eq!(c.lattice, base.lattice, "{name}: lattice");
        assert_eq!(c.learning, base.learning, "{name}: learning");
        assert!(
            c.tool.is_some() || c.drift.is_some(),
            "{name}: no perturbation"
        );
    }
}

/// The robust recipe is `redundant-5dof.toml` with remedies: the same `[learning]` otherwise, so
/// that the reproduction can apply it to every variant as "the paper's rule plus remedies".
#[test]
fn the_robust_recipe_is_the_paper_setup_plus_remedies() {
    let load = |name: &str| Config::parse(&common::config_text(name), Path::new(name)).unwrap();
    let base = load("redundant-5dof.toml").config;
    let mut robust = load("robust-5dof.toml").config;
    assert!(
        robust.learning.remedies.is_some(),
        "robust-5dof: no remedies"
    );
    assert_ne!(robust.name, base.name);
    robust.name = base.name.clone();
    robust.learning.remedies = None;
    assert_eq!(robust, base);
}

#[test]
fn top_level_values() {
    let b = "redundant-5dof.toml";
    rejected(b, &[("trials", i(0))], &["trials", "must be 1 ..="]);
    rejected(
        b,
        &[("trials", i(1_000_000_000))],
        &["trials", "must be 1 ..="],
    );
    rejected(b, &[("trials", i(-5))], &["trials", "invalid value"]);
    rejected(b, &[("trials", f(1.5))], &["trials", "expected u64"]);
    rejected(
        b,
        &[("trials", s("many"))],
        &["trials", "invalid type: string"],
    );
    rejected(b, &[("trials", None)], &["missing field `trials`"]);
    rejected(b, &[("name", s("  "))], &["name", "must not be empty"]);
    rejected(b, &[("name", s("two\nlines"))], &["name", "one line"]);
}

#[test]
fn arm_values() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("arm.base_height", f(-0.1))],
        &["arm.base_height: must be finite and >= 0"],
    );
    rejected(
        b,
        &[("arm.base_height", f(f64::NAN))],
        &["arm", "base_height", "finite"],
    );
    rejected(
        b,
        &[("arm.link_lengths", Some(Value::Array(vec![])))],
        &["link_lengths", "at least 1"],
    );
    rejected(
        b,
        &[("arm.link_lengths[1]", f(f64::NAN))],
        &["arm.link_lengths[1]: must be finite and > 0, got NaN"],
    );
    rejected(
        b,
        &[("arm.link_lengths[0]", f(f64::INFINITY))],
        &["link_lengths[0]", "finite and > 0"],
    );
    rejected(
        b,
        &[("arm.link_lengths[3]", f(0.0))],
        &["link_lengths[3]", "finite and > 0"],
    );
    rejected(
        b,
        &[("arm.link_lengths", Some(floats(&[1e308, 1e308])))],
        &["arm.link_lengths", "finite length"],
    );
    rejected(
        b,
        &[("arm.link_lengths", Some(floats(&[0.01; 80])))],
        &["arm.link_lengths", "at most 63 links"],
    );
    rejected(
        b,
        &[(
            "arm.joint_limits",
            Some(Value::Array(vec![floats(&[-1.0, 1.0])])),
        )],
        &["joint_limits", "5 (one per joint)"],
    );
    rejected(
        b,
        &[("arm.lenghts", f(1.0))],
        &["arm.lenghts", "unknown field `lenghts`", "expected one of"],
    );
    rejected(
        b,
        &[("arm.link_length", f(1.0))],
        &["arm.link_length", "did you mean `link_lengths`?"],
    );
}

#[test]
fn posture_intervals() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("postures.bend", Some(floats(&[-1.0, 1.0])))],
        &["postures.bend: must be an interval on one side of zero"],
    );
    rejected(
        b,
        &[("postures.yaw", Some(floats(&[1.0, -1.0])))],
        &["postures.yaw: must be [lo, hi]", "lo <= hi"],
    );
    rejected(
        b,
        &[("postures.shoulder", Some(floats(&[0.0, f64::INFINITY])))],
        &["postures.shoulder: must be [lo, hi] with both finite"],
    );
    rejected(
        b,
        &[("postures.yaw", Some(floats(&[-10.0, 10.0])))],
        &["postures.yaw", "one turn"],
    );
    rejected(
        b,
        &[("postures.yaw", Some(floats(&[0.0])))],
        &["postures.yaw", "expected an array of length 2"],
    );
}

#[test]
fn cameras() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("cameras.left.focal_length", f(0.0))],
        &["cameras.left: ", "focal_length must be finite and > 0"],
    );
    rejected(
        b,
        &[("cameras.right.focal_length", f(f64::NAN))],
        &["cameras.right: ", "focal_length"],
    );
    rejected(
        b,
        &[("cameras.left.retina_half_size", Some(floats(&[0.0, 0.6])))],
        &["cameras.left: ", "retina_half_size[0]", "> 0"],
    );
    rejected(
        b,
        &[("cameras.left.look_at", Some(floats(&[1.6, -0.45, 0.75])))],
        &["cameras.left: ", "look_at must differ from position"],
    );
    rejected(
        b,
        &[("cameras.right.up", Some(floats(&[-1.075, -0.45, -0.65])))],
        &["cameras.right: ", "up must be nonzero and not parallel"],
    );
    rejected(
        b,
        &[(
            "cameras.right.position",
            Some(floats(&[f64::INFINITY, 0.0, 0.0])),
        )],
        &["cameras.right: ", "position must be finite"],
    );
    // Inside the work space (still looking at its centre from there).
    rejected(
        b,
        &[("cameras.left.position", Some(floats(&[0.6, 0.1, 0.1])))],
        &[
            "cameras.left.position",
            "inside the work space",
            "outside it",
        ],
    );
    // Both cameras in one place: no stereo baseline.
    rejected(
        b,
        &[("cameras.right.position", Some(floats(&[1.6, -0.45, 0.75])))],
        &["cameras.right.position", "baseline"],
    );
    rejected(
        b,
        &[("cameras.left.focal_lenght", f(1.0))],
        &["cameras.left.focal_lenght", "did you mean `focal_length`?"],
    );
    rejected(
        b,
        &[("cameras.middle", Some(Value::Table(toml::Table::new())))],
        &["cameras.middle", "unknown field `middle`"],
    );
}

#[test]
fn work_space_box() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("work_space.min", Some(floats(&[0.8, -0.3, 0.0])))],
        &["work_space", "min < max"],
    );
    rejected(
        b,
        &[("work_space.max[2]", f(f64::NAN))],
        &["work_space", "finite"],
    );
    // Out of reach: the arm is 0.9 m long, its shoulder 0.3 m up.
    rejected(
        b,
        &[("work_space.max", Some(floats(&[1.2, 0.3, 0.2])))],
        &[
            "work_space",
            "not inside the reach of the arm",
            "0.000 .. 0.900 m",
        ],
    );
    // In reach but off the retinas: narrow the cameras' view to +-3 degrees.
    rejected(
        b,
        &[("cameras.left.retina_half_size", Some(floats(&[0.05, 0.05])))],
        &[
            "work_space",
            "not seen by both cameras",
            "outside the retina",
        ],
    );
    // In reach, but partly behind the cameras: move them to the box's side, looking away.
    rejected(
        b,
        &[
            ("cameras.left.position", Some(floats(&[0.4, -0.45, 0.1]))),
            ("cameras.left.look_at", Some(floats(&[0.4, -2.0, 0.1]))),
        ],
        &[
            "work_space",
            "not seen by both cameras",
            "left camera",
            "behind the camera",
        ],
    );
}

#[test]
fn lattice_shape() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("lattice.shape", Some(Value::Array(vec![])))],
        &["lattice.shape", ">= 1 axis"],
    );
    rejected(
        b,
        &[("lattice.shape[1]", i(0))],
        &["lattice.shape", "side 1 must be >= 1"],
    );
    rejected(
        b,
        &[("lattice.shape[0]", i(-7))],
        &["lattice.shape[0]", "invalid value"],
    );
    rejected(
        b,
        &[(
            "lattice.shape",
            Some(Value::Array(vec![Value::Integer(1000); 3])),
        )],
        &["lattice.shape", "at most 1000000 neurons"],
    );
    rejected(
        b,
        &[(
            "lattice.shape",
            Some(Value::Array(vec![Value::Integer(1 << 40); 2])),
        )],
        &["lattice.shape"],
    );
    rejected(
        b,
        &[("lattice.size", i(3))],
        &["lattice.size", "unknown field `size`", "expected `shape`"],
    );
}

#[test]
fn learning_params() {
    let b = "redundant-5dof.toml";
    let inline = |i: f64, f: f64| {
        let mut t = toml::Table::new();
        t.insert("initial".into(), Value::Float(i));
        t.insert("final".into(), Value::Float(f));
        Some(Value::Table(t))
    };
    rejected(
        b,
        &[("learning.eps", inline(0.0, 0.05))],
        &["learning.eps", "initial must be finite and > 0"],
    );
    rejected(
        b,
        &[("learning.sigma", inline(3.0, f64::INFINITY))],
        &["learning.sigma", "final must be finite and > 0"],
    );
    rejected(
        b,
        &[("learning.sigma_out", inline(f64::NAN, 0.1))],
        &["learning.sigma_out", "finite and > 0"],
    );
    rejected(
        b,
        &[("learning.eps_out", inline(1.5, 0.9))],
        &["learning.eps_out", "(0, 1]"],
    );
    rejected(
        b,
        &[("learning.t_max", f(0.0))],
        &["learning.t_max: expected a finite number > 0"],
    );
    rejected(
        b,
        &[("learning.t_max", f(f64::NAN))],
        &["learning.t_max: expected a finite number > 0"],
    );
    rejected(
        b,
        &[("learning.a_init_scale", f(-1.0))],
        &["learning.a_init_scale", "> 0"],
    );
    rejected(
        b,
        &[("learning.a_init_scale", f(1e300))],
        &["learning.a_init_scale", "(0, 1e6]"],
    );
    rejected(
        b,
        &[("learning.dv_min", f(f64::NEG_INFINITY))],
        &["learning.dv_min", "> 0"],
    );
    rejected(
        b,
        &[("learning.rule", s("neww"))],
        &[
            "learning.rule",
            "expected `new` or `old`",
            "did you mean `new`?",
        ],
    );
    rejected(
        b,
        &[("learning.eq5", s("printd"))],
        &["learning.eq5", "did you mean `printed`?"],
    );
    rejected(
        b,
        &[("learning.share_a", s("yes"))],
        &["learning.share_a", "bool"],
    );
    let e = rejected(
        b,
        &[
            ("learning.eps", inline(1.0, 0.05)),
            ("learning.eps.fnal", f(0.1)),
        ],
        &["learning.eps.fnal", "did you mean `final`?"],
    );
    assert!(e.contains("line "), "the line is given: {e}");
    rejected(
        b,
        &[("learning.sigma", None)],
        &["learning", "missing field `sigma`"],
    );
}

#[test]
fn tool_pickup() {
    let b = "tool-pickup.toml";
    let trials = common::config_table(b)["trials"].as_integer().unwrap();
    rejected(
        b,
        &[("tool.at_trial", i(trials))],
        &["tool.at_trial", "inside the run"],
    );
    rejected(b, &[("tool.at_trial", i(-1))], &["tool.at_trial"]);
    rejected(
        b,
        &[("tool.extra_fraction", f(f64::NAN))],
        &["tool.extra_fraction", "finite"],
    );
    rejected(
        b,
        &[("tool.extra_fraction", f(-2.0))],
        &["tool.extra_fraction", "last link stays > 0"],
    );
    // A tool so long the arm cannot fold back to the near side of the box.
    rejected(
        b,
        &[("tool.extra_fraction", f(2.0))],
        &["tool.extra_fraction", "reach of the arm with the tool"],
    );
    rejected(
        b,
        &[("tool.at", i(7000))],
        &["tool.at", "did you mean `at_trial`?"],
    );
}

#[test]
fn drift() {
    let b = "camera-drift.toml";
    let trials = common::config_table(b)["trials"].as_integer().unwrap();
    rejected(
        b,
        &[("drift.from_trial", i(trials))],
        &["drift.from_trial", "inside the run"],
    );
    rejected(
        b,
        &[("drift.over_trials", i(0))],
        &["drift.over_trials", "must be 1 ..= trials - from_trial"],
    );
    rejected(
        b,
        &[
            ("drift.from_trial", i(trials - 10)),
            ("drift.over_trials", i(11)),
        ],
        &["drift.over_trials", "= 10, got 11"],
    );
    for bad in [f64::NAN, f64::INFINITY, 91.0, -400.0] {
        rejected(
            b,
            &[("drift.camera_turn_deg", f(bad))],
            &["drift.camera_turn_deg", "[-90, 90] degrees"],
        );
    }
    // Turned 40 degrees, the left camera looks past the work space.
    rejected(
        b,
        &[("drift.camera_turn_deg", f(40.0))],
        &[
            "drift.camera_turn_deg",
            "% of the turn",
            "not seen by both cameras",
        ],
    );
    rejected(
        b,
        &[("drift.camera", s("middle"))],
        &["drift.camera", "`left`"],
    );
    rejected(
        b,
        &[("drift.base_height_fraction", f(f64::NAN))],
        &["drift.base_height_fraction", "finite"],
    );
    // The base rises 1.8 m: the box is out of reach.
    rejected(
        b,
        &[("drift.base_height_fraction", f(2.0))],
        &[
            "drift.base_height_fraction",
            "reach of the arm during the drift",
        ],
    );
    rejected(
        b,
        &[("drift.freez", Some(Value::Boolean(true)))],
        &["drift.freez", "did you mean `freeze`?"],
    );
    // Optional fields default: a drift of the base alone, frozen.
    let base = "redundant-5dof.toml";
    check(
        base,
        &[
            ("drift.from_trial", i(100)),
            ("drift.over_trials", i(50)),
            ("drift.base_height_fraction", f(0.02)),
            ("drift.freeze", Some(Value::Boolean(true))),
        ],
    )
    .unwrap();
}

/// The three-link arm written out as a chain with tight limits: the yaw turns +-1 rad, enough
/// for the work space (its near corners lie 0.71 rad to either side), and the elbow folds down
/// by up to 3 rad (2.31 rad reach the box's nearest point, 2.54 with a tool of a fifth of the
/// arm). A yaw offset of 0.5 rad takes the near right corner out of reach; an elbow offset of
/// 0.5 rad, which leaves a fold of 2.5 rad, the nearest point once the tool is on. Its postures
/// start around a home posture, as a chain's must.
fn limited_chain() -> Vec<(&'static str, Option<Value>)> {
    let arm: toml::Table = toml::from_str(
        r#"
        tip = { xyz = [0.45, 0.0, 0.0] }
        [[joints]]
        name = "yaw"
        axis = [0.0, 0.0, 1.0]
        limits = [-1.0, 1.0]
        [[joints]]
        name = "shoulder"
        origin = { xyz = [0.0, 0.0, 0.3] }
        axis = [0.0, -1.0, 0.0]
        limits = [-1.5, 1.8]
        [[joints]]
        name = "elbow"
        origin = { xyz = [0.45, 0.0, 0.0] }
        axis = [0.0, -1.0, 0.0]
        limits = [-3.0, 0.0]
        "#,
    )
    .unwrap();
    vec![
        ("arm", Some(Value::Table(arm))),
        ("postures", Some(Value::Table(toml::Table::new()))),
        ("postures.spread", f(0.3)),
    ]
}

/// `edits` and then a `[joint_offset]` table of `at_trial`, `joint` and `radians`.
fn offset(
    mut edits: Vec<(&'static str, Option<Value>)>,
    at_trial: i64,
    joint: i64,
    radians: f64,
) -> Vec<(&'static str, Option<Value>)> {
    edits.extend([
        ("joint_offset.at_trial", i(at_trial)),
        ("joint_offset.joint", i(joint)),
        ("joint_offset.radians", f(radians)),
    ]);
    edits
}

#[test]
fn joint_offset() {
    let b = "redundant-5dof.toml";
    let trials = common::config_table(b)["trials"].as_integer().unwrap();
    check(b, &offset(vec![], 100, 2, 0.2)).unwrap();
    // The bounds themselves are accepted: the last trial, the last joint, +-0.5 rad.
    check(b, &offset(vec![], trials - 1, 4, 0.5)).unwrap();
    check(b, &offset(vec![], 0, 0, -0.5)).unwrap();
    rejected(
        b,
        &offset(vec![], trials, 2, 0.2),
        &[
            "joint_offset.at_trial",
            &format!("inside the run (0 ..= trials - 1 = {})", trials - 1),
        ],
    );
    rejected(b, &offset(vec![], -1, 2, 0.2), &["joint_offset.at_trial"]);
    rejected(
        b,
        &offset(vec![], 100, 5, 0.2),
        &[
            "joint_offset.joint",
            "must be a joint of the arm, 0 ..= 4 (0-based",
            "got 5",
        ],
    );
    rejected(b, &offset(vec![], 100, -1, 0.2), &["joint_offset.joint"]);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.51, -0.6, 3.0] {
        rejected(
            b,
            &offset(vec![], 100, 2, bad),
            &["joint_offset.radians", "a number in [-0.5, 0.5] radians"],
        );
    }
    rejected(
        b,
        &[
            ("joint_offset.at_trial", i(100)),
            ("joint_offset.joint", i(2)),
            ("joint_offset.radian", f(0.2)),
        ],
        &["joint_offset.radian", "did you mean `radians`?"],
    );
    rejected(
        b,
        &[
            ("joint_offset.at_trial", i(100)),
            ("joint_offset.joint", i(2)),
        ],
        &["joint_offset", "missing field `radians`"],
    );
    rejected(
        b,
        &[("joint_ofset.at_trial", i(100))],
        &["joint_ofset", "did you mean `joint_offset`?"],
    );
    // A chain whose limits leave little room: its yaw shifted by 0.5 rad no longer turns the
    // arm to the box's near right corner; shifted by 0.2 rad it still does.
    let b = "three-link.toml";
    let chain = limited_chain();
    check(b, &chain).unwrap();
    check(b, &offset(chain.clone(), 100, 0, 0.2)).unwrap();
    rejected(
        b,
        &offset(chain.clone(), 100, 0, 0.5),
        &[
            "joint_offset.radians",
            "out of the reach of the arm with the joint offset within its joint limits",
        ],
    );
    // The elbow shifted up by 0.5 rad still folds enough, but not with the tool as well.
    check(b, &offset(chain.clone(), 100, 2, 0.5)).unwrap();
    let mut tooled = chain;
    tooled.extend([("tool.at_trial", i(200)), ("tool.extra_fraction", f(0.2))]);
    check(b, &tooled).unwrap();
    rejected(
        b,
        &offset(tooled, 100, 2, 0.5),
        &[
            "joint_offset.radians",
            "out of the reach of the arm with the joint offset and the tool within",
        ],
    );
}

/// A valid offset moves the arm from its trial on, and only the joint it names: the end effector
/// at a fixed posture is the plain arm's before, and the plain arm's at the shifted posture
/// after; composed with the tool as the tool composes with the arm.
#[test]
fn a_joint_offset_moves_the_arm_from_its_trial_on() {
    let parse = |name: &str, edits: &[(&str, Option<Value>)]| {
        let mut t = common::config_table(name);
        for (path, v) in edits {
            edit(&mut t, path, v.clone());
        }
        Config::parse(&toml::to_string(&t).unwrap(), Path::new(FILE)).unwrap()
    };
    let theta = [0.2, 0.6, -0.5, -0.4, -0.3];
    let mut shifted = theta;
    shifted[2] += 0.2;
    let setup = parse("redundant-5dof.toml", &offset(vec![], 100, 2, 0.2));
    let plain = &setup.arm;
    for t in [0, 99] {
        assert_eq!(setup.arm_at(t), *plain, "trial {t}");
        assert!(!setup.world_changes_at(t), "trial {t}");
    }
    assert!(setup.world_changes_at(100));
    assert!(!setup.world_changes_at(101));
    for t in [100, 101, setup.config.trials - 1] {
        let tip = setup.arm_at(t).end_effector(&theta);
        assert!(
            tip.distance(plain.end_effector(&shifted)) < 1e-12,
            "trial {t}: {tip} vs {}",
            plain.end_effector(&shifted)
        );
        assert!(tip.distance(plain.end_effector(&theta)) > 0.01, "trial {t}");
        assert_eq!(setup.arm_at(t).joint_limits(), plain.joint_limits());
    }
    // With the tool (picked up at 7000 in tool-pickup.toml): the offset from 100, both from
    // 7000 on.
    let setup = parse("tool-pickup.toml", &offset(vec![], 100, 2, 0.2));
    let tool = setup.config.tool.unwrap();
    let tooled = plain
        .with_tool(tool.extra_fraction * plain.total_length())
        .unwrap();
    let at = |t: u64| setup.arm_at(t).end_effector(&theta);
    assert!(at(99).distance(plain.end_effector(&theta)) < 1e-12);
    assert!(at(100).distance(plain.end_effector(&shifted)) < 1e-12);
    assert!(at(tool.at_trial - 1).distance(plain.end_effector(&shifted)) < 1e-12);
    assert!(at(tool.at_trial).distance(tooled.end_effector(&shifted)) < 1e-12);
    assert!(setup.world_changes_at(100) && setup.world_changes_at(tool.at_trial));
}

/// A config is copied into every map file (`origin.setup`, as TOML): one without the table
/// writes as before, with no `joint_offset` key; one with it writes it and reads back the same.
#[test]
fn a_joint_offset_serializes_only_when_there_is_one() {
    for name in common::reproduce_configs() {
        if name == "goal-babbling-5dof.toml" {
            continue; // not a setup
        }
        let setup = Config::parse(
            &common::config_text(&name),
            &common::root().join("configs").join(&name),
        )
        .unwrap();
        assert_eq!(setup.config.joint_offset, None);
        let text = toml::to_string(&setup.config).unwrap();
        assert!(!text.contains("joint_offset"), "{name}");
    }
    let mut t = common::config_table("redundant-5dof.toml");
    for (path, v) in offset(vec![], 100, 2, 0.2) {
        edit(&mut t, path, v);
    }
    let setup = Config::parse(&toml::to_string(&t).unwrap(), Path::new(FILE)).unwrap();
    let text = toml::to_string(&setup.config).unwrap();
    assert!(
        text.contains("[joint_offset]\nat_trial = 100\njoint = 2\nradians = 0.2\n"),
        "{text}"
    );
    let back = Config::parse(&text, Path::new(FILE)).unwrap();
    assert_eq!(back.config, setup.config);
}

#[test]
fn unknown_top_level_names() {
    let b = "redundant-5dof.toml";
    rejected(
        b,
        &[("trails", i(10))],
        &["trails", "did you mean `trials`?"],
    );
    rejected(
        b,
        &[("lattise", Some(Value::Table(toml::Table::new())))],
        &["lattise", "did you mean `lattice`?"],
    );
    let e = rejected(
        b,
        &[("colour", s("red"))],
        &["colour", "unknown field `colour`", "expected one of"],
    );
    assert!(
        !e.contains("did you mean"),
        "nothing is close to `colour`: {e}"
    );
}

#[test]
fn syntax_errors_give_the_line() {
    let text = common::config_text("redundant-5dof.toml").replacen("[lattice]", "[lattice", 1);
    let e = Config::parse(&text, Path::new(FILE))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(FILE) && e.contains("line "), "{e}");
}
