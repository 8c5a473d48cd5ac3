//! The suites' variants: names unique, shared variants run once and belong to every suite that
//! names them.

use std::path::Path;

use experiments::reproduce::variants_of;
use experiments::suites;

#[test]
fn shared_variants_run_once_for_every_suite_that_needs_them() {
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let all = variants_of(suites::ALL, &configs).unwrap();
    let mut names: Vec<&str> = all.iter().map(|v| v.id.as_str()).collect();
    names.sort_unstable();
    let before = names.len();
    names.dedup();
    assert_eq!(names.len(), before, "a variant runs twice");
    let get = |name: &str| all.iter().find(|v| v.id.as_str() == name).unwrap();
    assert_eq!(
        get("new-5dof").suites,
        [
            "redundancy",
            "ablations",
            "robustness",
            "held_out",
            "baselines"
        ]
    );
    assert_eq!(
        get("new-7dof").suites,
        ["ablations", "robustness", "held_out", "baselines"]
    );
    // A variant two suites test is tested at the checkpoints of both.
    let at = &get("new-5dof").test_at;
    for t in [0, 50, 200, 6000, 10_000] {
        assert!(at.contains(&t), "{t} in {at:?}");
    }
    assert!(at.windows(2).all(|w| w[0] < w[1]), "ascending, once each");
    assert!(
        get("old-5dof").test_at.is_empty(),
        "only what a measure reads is tested"
    );
    assert!(
        get("new-7dof").posture_paths,
        "the baselines suite measures J on the 7-joint arm"
    );
    assert_eq!(
        get("new-5dof-tool").suites,
        ["tool_pickup", "held_out", "baselines"]
    );
    assert_eq!(
        get("new-5dof-long").seeds.seeds(20),
        (0..10).collect::<Vec<_>>()
    );
    assert_eq!(
        get("remedy-baseline").seeds.seeds(20),
        (100..120).collect::<Vec<_>>(),
        "candidates run on the development seeds"
    );
    assert!(
        get("new-5dof").posture_paths,
        "Fig. 3 needs new-5dof's paths"
    );
    assert_eq!(get("old-3dof").suites, ["redundancy", "ablations"]);
    assert_eq!(get("new-3dof").suites, ["redundancy", "robustness"]);
    assert_eq!(get("new-5dof-eq5-full").suites, ["ablations"]);

    let alone = variants_of(&[&suites::ablations::Ablations], &configs).unwrap();
    assert_eq!(alone.len(), 27, "25 ablations and the two shipped robots");
    let new5 = alone.iter().find(|v| v.id.as_str() == "new-5dof").unwrap();
    assert_eq!(new5.suites, ["ablations"]);
    assert!(!new5.posture_paths);
    // Every ablation names its change, except the baselines, whose name says the rule.
    for v in &alone {
        let baseline = ["new-5dof", "old-5dof", "old-3dof"].contains(&v.id.as_str())
            || v.id.as_str().ends_with("-drift");
        assert_eq!(v.change.is_empty(), baseline, "{}: {:?}", v.id, v.change);
    }
}
