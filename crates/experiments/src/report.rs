//! `report.md`: the claims table, the figures, the parameters and the seed statistics.

use std::fmt::Write;

use crate::reproduce::Summary;
use crate::run::error_at;
use crate::stats::{mean, median, quantile};
use crate::suites::VariantResult;

/// A fraction in percent with three decimals, `n/a` if not finite.
pub fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.3}%", 100.0 * x)
    } else {
        "n/a".into()
    }
}

/// A trial count over seeds: `never` where infinite (a level never reached), `n/a` where NaN.
pub fn trials(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0}")
    } else if x.is_nan() {
        "n/a".into()
    } else {
        "never".into()
    }
}

/// A claim's number: three decimals, none from 100 on; `inf` (a ratio over 0, a trial count
/// never reached) and `n/a` (not measurable) where not finite.
fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "n/a".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 1.0 || x == 0.0 {
        format!("{x:.3}")
    } else {
        // Three significant digits: 0.0039 must not print as 0.004 next to a median of 0.0038.
        let digits = (2 - x.abs().log10().floor() as i32) as usize;
        format!("{x:.digits$}")
    }
}

/// Renders the report: the claims, the `figures` written (file, caption), the error of every
/// variant, the ablation suite's section if it ran, the counters and the configs.
pub fn render(
    summary: &Summary,
    results: &[VariantResult],
    figures: &[(&str, &str)],
    ablations: Option<&str>,
) -> String {
    let mut s = String::new();
    let seeds = summary.seeds;
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(
        s,
        "Martinetz, Ritter & Schulten, *Learning of Visuomotor-Coordination of a Robot Arm with \
         Redundant Degrees of Freedom*. Produced by `cargo xtask reproduce` at commit `{}`, \
         seeds 0..{} ({} seeds). Every number below is measured in this run; every threshold \
         was fixed before the first run (issue \"experiments\") and is judged on the median over seeds.\n",
        summary.commit,
        seeds.saturating_sub(1),
        seeds
    );
    let _ = writeln!(s, "## Claims\n");
    let _ = writeln!(
        s,
        "| id | the paper | measured as | threshold | median | mean | 10-90% | seeds passing | verdict |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for c in &summary.claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} {} | {} | {} | {} .. {} | {} | **{}** |",
            c.id,
            c.statement,
            c.metric,
            c.direction.symbol(),
            num(c.threshold),
            num(c.measured),
            num(c.mean),
            num(c.p10),
            num(c.p90),
            c.seeds_passing.map_or_else(
                || format!("one value over {}", c.seeds),
                |n| format!("{n}/{}", c.seeds)
            ),
            if c.pass { "pass" } else { "FAIL" }
        );
    }
    let failing: Vec<_> = summary.claims.iter().filter(|c| !c.pass).collect();
    if !failing.is_empty() {
        let _ = writeln!(
            s,
            "\nFailing claims ({}): {}. The analysis of each is in \
            `docs/reproduction/README.md`; the seed-by-seed values are in `summary.json` (`per_seed`).",
            failing.len(),
            failing
                .iter()
                .map(|c| c.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }

    let _ = writeln!(s, "\n## Figures\n");
    for (f, caption) in figures {
        let _ = writeln!(s, "![{caption}]({f})\n\n{caption}\n");
    }

    let _ = writeln!(s, "## Error by variant\n");
    let _ = writeln!(
        s,
        "Error at trial t: the mean of the per-trial error `|x - x_f| / D` over trials t-50 .. t+49 (spec §4), per seed; then median [10%, 90%] over seeds. `D` is the work space's longest edge.\n"
    );
    let ts = [50usize, 200, 1000, 6000, 9950];
    let _ = writeln!(
        s,
        "| variant | t=50 | t=200 | t=1000 | t=6000 | t=9950 | mean at 6000 | trials to 1% (median) | seeds below 1% at 6000 |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in results {
        let mut row = format!("| {} |", r.variant.name);
        for &t in &ts {
            let e: Vec<f64> = r.seeds.iter().map(|x| error_at(&x.errors, t)).collect();
            let _ = write!(
                row,
                " {} [{}, {}] |",
                pct(median(&e)),
                pct(quantile(&e, 0.1)),
                pct(quantile(&e, 0.9))
            );
        }
        let e6: Vec<f64> = r.seeds.iter().map(|x| error_at(&x.errors, 6000)).collect();
        let to1 = crate::ablations::trials_to_level_per_seed(r);
        let below = e6.iter().filter(|&&e| e < crate::suites::LEVEL).count();
        let _ = writeln!(
            row,
            " {} | {} | {}/{} |",
            pct(mean(&e6)),
            trials(median(&to1)),
            below,
            r.seeds.len()
        );
        s.push_str(&row);
    }
    let _ = writeln!(
        s,
        "\nIn metres, multiply by D; as a fraction of the arm's total link length, multiply by D / L:\n"
    );
    for r in results {
        let c = &r.variant.setup.config;
        let d = c.work_space.linear_dimension();
        let l = r.variant.setup.arm.total_length();
        let e6: Vec<f64> = r.seeds.iter().map(|x| error_at(&x.errors, 6000)).collect();
        let _ = writeln!(
            s,
            "- {}: D = {d} m, L = {l} m; median error at 6000 = {:.2} mm = {} of L",
            r.variant.name,
            1000.0 * d * median(&e6),
            pct(median(&e6) * d / l)
        );
    }

    if let Some(section) = ablations {
        let _ = writeln!(s);
        s.push_str(section);
    }

    let _ = writeln!(s, "\n## Counters (summed over seeds)\n");
    let _ = writeln!(
        s,
        "Trials of a frozen drift run after the drift's start only reach (`Network::reach`): they \
         are neither learning trials nor counted here.\n"
    );
    let _ = writeln!(
        s,
        "| variant | learning trials | eq. (3) skipped | target unseen | gross move unseen | fine move unseen | eq. (5) non-finite |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in results {
        let sum =
            |f: fn(&visuomotor::Stats) -> u64| r.seeds.iter().map(|x| f(&x.stats)).sum::<u64>();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.variant.name,
            sum(|x| x.trials),
            sum(|x| x.a_updates_skipped),
            sum(|x| x.unseen_target),
            sum(|x| x.unseen_gross),
            sum(|x| x.unseen_fine),
            sum(|x| x.theta_updates_skipped)
        );
    }

    let _ = writeln!(s, "\n## Parameters\n");
    for (name, config) in &summary.config {
        let _ = writeln!(
            s,
            "`{name}`, as parsed (the file itself says where each value comes from):\n"
        );
        let _ = writeln!(
            s,
            "```toml\n{}```\n",
            toml::to_string(config).unwrap_or_default()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn claim_numbers_keep_three_significant_digits() {
        assert_eq!(num(0.0039), "0.00390");
        assert_eq!(num(0.00380), "0.00380");
        assert_eq!(num(0.114), "0.114");
        assert_eq!(num(0.0), "0.000");
        assert_eq!(num(2.449), "2.449");
        assert_eq!(num(1141.0), "1141");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(f64::NAN), "n/a");
        assert_eq!(num(-1.878), "-1.878");
        assert_eq!(num(-0.05), "-0.0500");
    }
}
