//! Draws a demo of `figures::traces` (made-up diagnostics of two seeds, shaped like a run's) and
//! writes it to `$TMPDIR/traces_demo.svg` (or the path given as the first argument).
//!
//! `cargo run -p figures --example traces_demo && rsvg-convert -o /tmp/traces_demo.png /tmp/traces_demo.svg`

use figures::{Line, Scale, TracePanel, traces};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let trials: Vec<f64> = (0..100).map(|k| 100.0 * (k + 1) as f64).collect();
    let curve = |f: &dyn Fn(f64) -> f64| trials.iter().map(|&t| f(t)).collect::<Vec<f64>>();
    let line = |label: &str, dashed: bool, values: Vec<f64>| Line {
        label: label.into(),
        trials: trials.clone(),
        values,
        dashed,
    };
    let rise = |to: f64, tau: f64| move |t: f64| to * (1.0 - (-t / tau).exp());
    let sigmas = TracePanel {
        title: "singular values of J_v A_s".into(),
        y_desc: "median over neurons".into(),
        scale: Scale::Linear { lo: 0.0, hi: 1.3 },
        lines: vec![
            line("sigma1", false, curve(&|t| 1.0 + 0.6 * (-t / 300.0).exp())),
            line("sigma2", false, curve(&rise(0.97, 400.0))),
            line("sigma3", false, curve(&rise(0.93, 1500.0))),
            line("sigma1", true, curve(&|t| 1.02 + 0.5 * (-t / 250.0).exp())),
            line("sigma2", true, curve(&rise(0.95, 350.0))),
            line("sigma3", true, curve(&|t| 0.08 + 0.1 * (-t / 2000.0).exp())),
        ],
        references: vec![(0.5, "collapsed below".into())],
        kinds: Some(("seed 0".into(), "seed 1".into())),
    };
    let share = TracePanel {
        title: "collapsed neurons".into(),
        y_desc: "share of neurons with a collapsed direction".into(),
        scale: Scale::Linear { lo: 0.0, hi: 1.0 },
        lines: vec![
            line("collapsed share", false, curve(&|t| (-t / 900.0).exp())),
            line(
                "collapsed share",
                true,
                curve(&|t| 0.55 + 0.45 * (-t / 500.0).exp()),
            ),
        ],
        references: vec![],
        kinds: Some(("seed 0".into(), "seed 1".into())),
    };
    let mut gross = curve(&|t| 30.0 * (-t / 1200.0).exp() + 0.4);
    gross[40..45].fill(f64::NAN);
    let error = TracePanel {
        title: "positioning error".into(),
        y_desc: "error (% of D)".into(),
        scale: Scale::Log,
        lines: vec![
            line(
                "fine move",
                false,
                curve(&|t| 8.0 * (-t / 900.0).exp() + 0.08),
            ),
            line("gross move", false, gross),
            line(
                "fine move",
                true,
                curve(&|t| 8.0 * (-t / 900.0).exp() + 1.6),
            ),
        ],
        references: vec![(1.0, "1% of D".into())],
        kinds: Some(("seed 0".into(), "seed 1".into())),
    };
    let svg = traces(&[sigmas, share, error])?;
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        std::env::temp_dir()
            .join("traces_demo.svg")
            .display()
            .to_string()
    });
    std::fs::write(&path, svg)?;
    Ok(())
}
