//! The retinas suite: what real images do to the learner. The 5-joint setup with cameras whose
//! retinas are pixels (640 across), with Gaussian pixel noise on every image (target and end
//! effector) and, in one variant, a 2 cm marker that the arm's links can hide from a camera;
//! each map tested on the held-out targets with the cameras' limit beside it (the true-Jacobian
//! servo from the map's own gross posture through the same images:
//! [`runs::test_protocol::limit`]), and its error reported as a ratio to that limit. The
//! verdict knows the noise: a map converges when its error after one correction is at most the
//! larger of 1% of `D` and 1.5 x the limit's.

use std::fmt::Write;
use std::path::Path;

use stereo_vision::Retina;
use visuomotor::Rule;

use super::{Context, Parts, Suite};
use crate::Error;
use crate::catalogue::{FIVE_JOINT_CONFIG, edited, load};
use crate::claims::{Claim, Direction, Row, claim};
use crate::study::{Results, SeedResult, Variant, VariantId, VariantResult};
use runs::diagnose::NOISE_MARGIN;
use runs::measure::LEVEL;
use runs::test_protocol::Checkpoint;

/// The suite's name in output files.
pub const NAME: &str = "retinas";

/// Pixels across a retina's full width.
const PIXELS: u32 = 640;
/// The pixel noise levels (standard deviation per image coordinate, pixels); 0: rounding to the
/// pixel grid only.
const NOISE: [f64; 4] = [0.0, 0.1, 0.3, 1.0];
/// The occlusion variant's noise and marker radius (a 2 cm marker).
const OCCLUDED_NOISE: f64 = 0.3;
const MARKER_RADIUS: f64 = 0.01;
/// The checkpoints: early and at the end of the run.
const EARLY: u64 = 1000;
const END: u64 = 10_000;

fn noise_id(noise: f64) -> VariantId {
    VariantId::made(format!("new-5dof-retina-{noise}px"))
}

/// The variant whose marker the arm can hide.
pub(crate) const OCCLUDED: VariantId = VariantId::fixed("new-5dof-retina-occluded");

/// Every variant of the suite, in table order.
fn ids() -> Vec<VariantId> {
    let mut ids: Vec<VariantId> = NOISE.iter().map(|&n| noise_id(n)).collect();
    ids.push(OCCLUDED);
    ids
}

/// The suite's variants: the paper's setup with retinas of pixels.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let retina = |noise_px, marker_radius| Retina {
        pixels: PIXELS,
        noise_px,
        marker_radius,
    };
    let mut v = Vec::new();
    for noise in NOISE {
        let change = format!("cameras.retina = {PIXELS} px, noise {noise} px");
        v.push(edited(NAME, &five, noise_id(noise), change, |c| {
            c.cameras.retina = Some(retina(noise, None));
        })?);
    }
    let change = format!(
        "cameras.retina = {PIXELS} px, noise {OCCLUDED_NOISE} px, a {} cm marker the arm hides",
        200.0 * MARKER_RADIUS
    );
    v.push(edited(NAME, &five, OCCLUDED, change, |c| {
        c.cameras.retina = Some(retina(OCCLUDED_NOISE, Some(MARKER_RADIUS)));
    })?);
    Ok(v.into_iter()
        .map(|mut v| {
            v.suites = vec![NAME];
            v.params.rule = Rule::New;
            // The suite reads its test curves; the learning-curve files keep the paper's suites.
            v.curves = false;
            v.tested_at([EARLY, END])
        })
        .collect())
}

/// A seed's checkpoint at `trial` and the limit's, if tested.
fn pair(s: &SeedResult, trial: u64) -> Option<(&Checkpoint, &Checkpoint)> {
    let t = s.test.as_ref()?;
    let i = t.checkpoints.iter().position(|c| c.trial == trial)?;
    Some((&t.checkpoints[i], t.limits.get(i)?))
}

/// Per seed, `f` of its checkpoint at `trial` and the limit's (NaN where not tested).
fn per_seed(
    r: &VariantResult,
    trial: u64,
    f: impl Fn(&Checkpoint, &Checkpoint) -> f64,
) -> Vec<f64> {
    r.seeds
        .iter()
        .map(|s| pair(s, trial).map_or(f64::NAN, |(c, l)| f(c, l)))
        .collect()
}

/// The learner's error after `k` corrections over the limit's, per seed (medians or 90th
/// percentiles of the targets).
fn ratio(r: &VariantResult, trial: u64, k: usize, p90: bool) -> Vec<f64> {
    per_seed(r, trial, |c, l| {
        let (e, le) = (c.at(k), l.at(k));
        if p90 {
            e.p90_m / le.p90_m
        } else {
            e.median_m / le.median_m
        }
    })
}

/// Whether a seed converged by the noise-aware verdict: its median error after one correction
/// at most the larger of [`LEVEL`] x `D` and [`NOISE_MARGIN`] x the limit's.
fn converged(r: &VariantResult) -> Vec<f64> {
    let d = r.variant.setup.config.work_space.linear_dimension();
    per_seed(r, END, |c, l| {
        let level = (LEVEL * d).max(NOISE_MARGIN * l.at(1).median_m);
        f64::from(u8::from(c.at(1).median_m <= level))
    })
}

/// Whether a seed's error after three corrections is worse than after one, at the median or
/// the 90th percentile of the targets.
fn three_worse_than_one(r: &VariantResult) -> Vec<f64> {
    per_seed(r, END, |c, _| {
        let (one, three) = (c.at(1), c.at(3));
        f64::from(u8::from(
            three.median_m > one.median_m || three.p90_m > one.p90_m,
        ))
    })
}

/// Per seed, its worst value of `f` over `variants` by `pick` (`f64::max` where larger is
/// worse, `f64::min` where smaller is), so that a seed passes only where every level does; NaN
/// where any is.
fn worst(
    results: &Results,
    variants: &[VariantId],
    f: impl Fn(&VariantResult) -> Vec<f64>,
    pick: fn(f64, f64) -> f64,
) -> Result<Vec<f64>, Error> {
    let mut out: Option<Vec<f64>> = None;
    for id in variants {
        let v = f(results.get(id)?);
        out = Some(match out {
            None => v,
            Some(o) => (o.iter().zip(&v))
                .map(|(&a, &b)| {
                    if a.is_nan() || b.is_nan() {
                        f64::NAN
                    } else {
                        pick(a, b)
                    }
                })
                .collect(),
        });
    }
    Ok(out.unwrap_or_default())
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("N1", 1.1, Direction::AtMost),
    Row::median("N2", 1.2, Direction::AtMost),
    Row::median("N3", 1.3, Direction::AtMost),
    Row::median("N4", 1.0, Direction::AtLeast),
    Row::median("N5", 0.0, Direction::AtMost),
    Row::median("N6", 1.2, Direction::AtMost),
    Row::median("N7", 2.0, Direction::AtMost),
];

/// The suite's claims (the project's targets for real images; the paper says nothing of them).
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    let noisy: Vec<VariantId> = NOISE.iter().map(|&n| noise_id(n)).collect();
    let occluded = OCCLUDED;
    let levels = format!("{PIXELS} px retinas, noise {NOISE:?} px (each seed's worst level)");
    Ok(vec![
        claim(
            CLAIMS,
            "N1",
            "under pixel noise the map ends near the cameras' limit",
            &format!("median test error after 3 corrections at {END} / the limit's, {levels}"),
            worst(results, &noisy, |r| ratio(r, END, 3, false), f64::max)?,
        )?,
        claim(
            CLAIMS,
            "N2",
            "... and gets there early",
            &format!("the same at trial {EARLY}"),
            worst(results, &noisy, |r| ratio(r, EARLY, 3, false), f64::max)?,
        )?,
        claim(
            CLAIMS,
            "N3",
            "the paper's reach (one correction) near the limit's one step",
            &format!(
                "median test error after 1 correction at {END} / the limit's after 1, {levels}"
            ),
            worst(results, &noisy, |r| ratio(r, END, 1, false), f64::max)?,
        )?,
        claim(
            CLAIMS,
            "N4",
            "every seed converges by a verdict that knows the noise",
            &format!(
                "seeds whose median error after 1 correction at {END} is <= max(1% of D, {NOISE_MARGIN} x the limit's), at every level (1 = yes)"
            ),
            worst(results, &noisy, converged, f64::min)?,
        )?,
        claim(
            CLAIMS,
            "N5",
            "more corrections never hurt: the guard earns its place under noise",
            &format!(
                "seeds whose median or 90th percentile after 3 corrections at {END} is above after 1, at any level (0 = none)"
            ),
            worst(results, &noisy, three_worse_than_one, f64::max)?,
        )?,
        claim(
            CLAIMS,
            "N6",
            "with a marker the arm hides, still near the limit",
            &format!(
                "median test error after 3 corrections at {END} / the limit's, noise {OCCLUDED_NOISE} px, a {} cm marker",
                200.0 * MARKER_RADIUS
            ),
            ratio(results.get(&occluded)?, END, 3, false),
        )?,
        claim(
            CLAIMS,
            "N7",
            "... and no region of the work space is starved",
            &format!("90th percentile after 3 corrections at {END} / the limit's, the same"),
            ratio(results.get(&occluded)?, END, 3, true),
        )?,
    ])
}

/// The median over seeds of `xs`, NaN left out.
fn median(xs: &[f64]) -> f64 {
    runs::stats::median(xs)
}

/// The section: per variant, the learner's and the limit's errors (mm) and their ratios.
fn section(ctx: &Context<'_>) -> Result<String, Error> {
    let mut s = String::new();
    writeln!(
        s,
        "Cameras with retinas of {PIXELS} pixels across (1 px = {:.4} mm of image plane per m of \
         depth at focal length 1), Gaussian noise on every image coordinate, rounded to the pixel \
         centre; the limit is a visual servo with the true Jacobian of the image map from the \
         map's own gross posture, through the same noisy images (the same noise streams), with \
         the same number of plain steps. Medians over seeds of each seed's median over the 500 \
         held-out targets, mm; ratios are the medians over seeds of each seed's ratio.\n",
        1.2 / f64::from(PIXELS) * 1000.0
    )
    .expect("a string");
    for (label, results) in [("robust recipe", ctx.robust), ("paper's rule", ctx.paper)] {
        if results.iter().next().is_none() {
            continue;
        }
        writeln!(s, "**{label}**\n").expect("a string");
        writeln!(
            s,
            "| variant | trial | k = 1 | limit k = 1 | ratio | k = 3 | limit k = 3 | ratio | p90 k = 3 | limit p90 | ratio | lost | converged |"
        )
        .expect("a string");
        writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|").expect("a string");
        for id in ids() {
            let r = results.get(&id)?;
            for trial in [EARLY, END] {
                let mm = |f: &dyn Fn(&Checkpoint, &Checkpoint) -> f64| {
                    median(&per_seed(r, trial, |c, l| 1000.0 * f(c, l)))
                };
                let conv = converged(r);
                let n = conv.iter().filter(|c| **c == 1.0).count();
                writeln!(
                    s,
                    "| {id} | {trial} | {:.3} | {:.3} | {:.2} | {:.4} | {:.4} | {:.2} | {:.3} | {:.3} | {:.2} | {} | {} |",
                    mm(&|c, _| c.at(1).median_m),
                    mm(&|_, l| l.at(1).median_m),
                    median(&ratio(r, trial, 1, false)),
                    mm(&|c, _| c.at(3).median_m),
                    mm(&|_, l| l.at(3).median_m),
                    median(&ratio(r, trial, 3, false)),
                    mm(&|c, _| c.at(3).p90_m),
                    mm(&|_, l| l.at(3).p90_m),
                    median(&ratio(r, trial, 3, true)),
                    median(&per_seed(r, trial, |c, _| c.lost as f64)),
                    if trial == END {
                        format!("{n} of {}", conv.len())
                    } else {
                        String::new()
                    },
                )
                .expect("a string");
            }
        }
        s.push('\n');
    }
    Ok(s)
}

/// The retinas suite.
pub struct Retinas;

impl Suite for Retinas {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "retinas"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        ids()
    }
    fn claim_rows(&self) -> &'static [Row] {
        CLAIMS
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let mut parts = Parts::with_claims(ctx, claims)?;
        parts.section = Some(section(ctx)?);
        Ok(parts)
    }
}
