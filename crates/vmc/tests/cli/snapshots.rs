//! `vmc train --snapshots/--plot/--view` and `vmc view`: snapshots leave the learning as it is,
//! bad lists are refused naming `--snapshots`, and the viewer is the same page however it is
//! made.

use super::common;
use std::path::Path;

fn train(out: &Path, extra: &[&str]) -> std::process::Output {
    let cfg = common::root().join("configs/redundant-5dof.toml");
    let mut args = vec![
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--trials",
        "300",
        "--seed",
        "4",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    common::vmc_ok_or_message(&args)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn snapshots_leave_the_learning_as_it_is_and_feed_the_figures_and_the_viewer() {
    let dir = common::scratch("snapshots");
    let (plain, snap) = (dir.join("plain"), dir.join("snap"));
    assert!(train(&plain, &[]).status.success());
    let plot = dir.join("plot");
    let o = train(
        &snap,
        &[
            "--snapshots",
            "300,0,100",
            "--diagnostics",
            "--plot",
            plot.to_str().unwrap(),
            "--view",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["map.json", "learning_curve.csv"] {
        assert!(
            read(&plain.join(f)) == read(&snap.join(f)),
            "{f} differs with snapshots"
        );
    }
    assert!(!plain.join("snapshots.json").exists() && !plain.join("viewer.html").exists());

    let file: serde_json::Value =
        serde_json::from_slice(&read(&snap.join("snapshots.json"))).expect("snapshots.json parses");
    assert_eq!(file["shape"], serde_json::json!([7, 12, 4]));
    let snaps = file["snapshots"].as_array().unwrap();
    let trials: Vec<u64> = snaps.iter().map(|s| s["trial"].as_u64().unwrap()).collect();
    assert_eq!(trials, [0, 100, 300], "sorted");
    for s in snaps {
        assert_eq!(s["w"].as_array().unwrap().len(), 336);
        assert_eq!(s["gross_end"].as_array().unwrap().len(), 336);
        assert_eq!(s["reaches"].as_array().unwrap().len(), 5);
    }
    assert_ne!(
        snaps[0]["w"], snaps[2]["w"],
        "the map learnt between snapshots"
    );
    // The trained map's w are the last snapshot's.
    let map: serde_json::Value = serde_json::from_slice(&read(&snap.join("map.json"))).unwrap();
    let w0 = &snaps[2]["w"][0];
    assert_eq!(w0, &map["w"][0]);

    for f in ["learning_curve.svg", "postures.svg", "fig9_unfolding.svg"] {
        let svg = String::from_utf8(read(&plot.join(f))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}"
        );
    }
    let fig9 = String::from_utf8(read(&plot.join("fig9_unfolding.svg"))).unwrap();
    for title in [
        "initial map: camera 1",
        "100 trials: top (x-y)",
        "300 trials: side",
    ] {
        assert!(fig9.contains(title), "fig. 9 lacks {title:?}");
    }

    // vmc view makes the page --view made, to the byte.
    let page = dir.join("page.html");
    let o = common::vmc_ok_or_message(&[
        "view",
        "--run",
        snap.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = read(&page);
    assert!(html == read(&snap.join("viewer.html")));
    let html = String::from_utf8(html).unwrap();
    assert!(html.contains("\"snapshots\":[{\"trial\":0") && html.trim_end().ends_with("</html>"));

    // A run without snapshots has nothing to view.
    let o = common::vmc_ok_or_message(&["view", "--run", plain.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("snapshots.json") && stderr.contains("vmc train --view"),
        "says how to make snapshots: {stderr}"
    );
}

#[test]
fn bad_snapshot_lists_are_refused_naming_the_option() {
    let dir = common::scratch("snapshots-bad");
    for (list, says) in [
        ("0,400", "beyond the run's 300 trials"),
        ("0,100,100", "trial 100 twice"),
        ("0,x", "\"x\" is not a trial"),
        ("", "at least one trial"),
    ] {
        let o = train(&dir.join("run"), &["--snapshots", list]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{list}: {stderr}");
        assert!(
            stderr.contains("--snapshots") && stderr.contains(says),
            "{list}: {stderr}"
        );
    }
    assert!(
        !dir.join("run/map.json").exists(),
        "refused before training"
    );
}
