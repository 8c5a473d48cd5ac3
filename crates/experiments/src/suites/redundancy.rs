//! The redundancy suite: the paper's main experiment, the 5-joint arm (two joints redundant)
//! against a 3-joint arm, each with the new and the old rule. Claims C1, C2, C3, C6, C7 and
//! C11; Fig. 1 (the setup), Fig. 2's first panel and Fig. 3 (postures along a diagonal).

use std::path::Path;

use visuomotor::Rule;

use super::{Context, Figure, Parts, Suite, curve_panel};
use crate::Error;
use crate::catalogue::{
    FIVE_JOINT_CONFIG, NEW_3DOF, NEW_5DOF, OLD_3DOF, OLD_5DOF, THREE_JOINT_CONFIG, landmarks, load,
};
use crate::claims::{Claim, Direction, Row, claim};
use crate::measures::window_words;
use crate::study::{Results, SeedResult, Variant, VariantId, VariantResult};
use figures::{self, CurvePanel};
use runs::files::{write_atomic, write_bytes};
use runs::measure::{PATH_POINTS, error_at};
use runs::plots::{postures_view, setup_view};
use runs::snapshots::unfolding_trials;
use runs::stats::median;

/// The suite's name in output files.
pub const NAME: &str = "redundancy";

/// The suite's variants.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let three = load(configs, THREE_JOINT_CONFIG)?;
    let mut new5 = Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New);
    new5.posture_paths = true;
    Ok(vec![
        new5,
        Variant::with_rule(NAME, OLD_5DOF, &five, Rule::Old),
        Variant::with_rule(NAME, NEW_3DOF, &three, Rule::New),
        Variant::with_rule(NAME, OLD_3DOF, &three, Rule::Old),
    ])
}

/// The variants the suite reads.
pub fn needs() -> Vec<VariantId> {
    vec![NEW_5DOF, OLD_5DOF, NEW_3DOF, OLD_3DOF]
}

fn path(s: &SeedResult) -> &runs::measure::Paths {
    s.paths.as_ref().expect("new-5dof measures posture paths")
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("C1", 0.065, Direction::AtMost),
    Row::median("C2", 0.0039, Direction::AtMost),
    Row::median("C3", 0.01, Direction::AtMost),
    Row::median("C6a", 0.3, Direction::AtMost),
    Row::median("C6b", 4.0, Direction::AtMost),
    Row::median("C7", 0.5, Direction::AtMost),
    Row::median("C11", 2.0, Direction::AtMost),
];

/// C1, C2, C3, C6, C7, C11, from `new-5dof` (with posture paths) and `new-3dof`.
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    use landmarks::{EARLY, LATE, START};
    let (new5, new3) = (results.get(&NEW_5DOF)?, results.get(&NEW_3DOF)?);
    let at = |t: usize| format!("error at t={t} ({}, fraction of D)", window_words(t));
    Ok(vec![
        claim(
            CLAIMS,
            "C1",
            &format!("about 5% error after {EARLY} trials"),
            &format!("{}, new rule, 5 joints", at(EARLY)),
            new5.errors_at(EARLY),
        )?,
        claim(
            CLAIMS,
            "C2",
            &format!("about 0.3% error after {LATE} trials"),
            &format!("{}, new rule, 5 joints", at(LATE)),
            new5.errors_at(LATE),
        )?,
        claim(
            CLAIMS,
            "C3",
            "the error decays to below 1% of its initial value",
            &format!("error at t={LATE} / error at t={START}, new rule, 5 joints"),
            new5.per_seed(|s| error_at(&s.errors, LATE) / error_at(&s.errors, START)),
        )?,
        claim(
            CLAIMS,
            "C6a",
            "smooth postures along a diagonal after learning (Fig. 3)",
            &format!(
                "posture path J = sum |theta_k+1 - theta_k| over {PATH_POINTS} diagonal targets: trained / initial"
            ),
            new5.per_seed(|s| {
                let p = path(s);
                p.trained.total_variation() / p.initial.total_variation()
            }),
        )?,
        claim(
            CLAIMS,
            "C6b",
            "smooth postures along a diagonal after learning (Fig. 3): no jumps",
            "trained posture path: largest step / mean step",
            new5.per_seed(|s| {
                let p = path(s);
                p.trained.largest_step() / p.trained.mean_step()
            }),
        )?,
        claim(
            CLAIMS,
            "C7",
            "the map minimises joint-angle variation over the work space",
            "lattice smoothness (mean |theta_r - theta_r'| over lattice neighbours): end / start",
            new5.per_seed(|s| s.smoothness_end / s.smoothness_start),
        )?,
        claim(
            CLAIMS,
            "C11",
            "redundancy does not hurt learning",
            &format!("error at t={LATE}, new rule: 5 joints / 3 joints (paired by seed)"),
            new5.errors_at(LATE)
                .iter()
                .zip(new3.errors_at(LATE))
                .map(|(a, b)| a / b)
                .collect(),
        )?,
    ])
}

/// Fig. 2's panel: 5 vs 3 joints, new vs old rule.
pub(crate) fn fig2_panel(results: &Results) -> Result<CurvePanel, Error> {
    curve_panel(
        "5 vs 3 joints, new vs old rule",
        results,
        &needs(),
        0,
        Vec::new(),
    )
}

/// Fig. 1 (the setup) and Fig. 3 (the postures), both of the representative seed.
pub fn figures(results: &Results) -> Result<Vec<Figure>, Error> {
    let new5 = results.get(&NEW_5DOF)?;
    let draw = |file, svg: Result<String, figures::FigureError>| {
        svg.map_err(|source| runs::Error::Figure { file, source })
    };
    Ok(vec![
        Figure {
            file: "fig1_setup.svg",
            caption: "Fig. 1: the arm, the cameras and the work space (side and top view).".into(),
            svg: draw("fig1_setup.svg", setup_figure(new5))?,
        },
        Figure {
            file: "fig3_postures.svg",
            caption: format!(
                "Fig. 3: postures along the work-space diagonal, initial, trained and \
                 pseudo-inverse reference (the median seed by error at t={}).",
                landmarks::LATE
            ),
            svg: draw("fig3_postures.svg", postures_figure(new5))?,
        },
    ])
}

/// The seed whose error at [`landmarks::LATE`] is the median one (ties to the lower seed): the
/// run the posture figures show, so that they are neither the best nor the worst case.
pub(crate) fn representative_seed(v: &VariantResult) -> usize {
    let e = v.errors_at(landmarks::LATE);
    let m = median(&e);
    (0..e.len())
        .min_by(|&a, &b| (e[a] - m).abs().total_cmp(&(e[b] - m).abs()))
        .unwrap_or(0)
}

fn postures_figure(v: &VariantResult) -> Result<String, figures::FigureError> {
    let s = &v.seeds[representative_seed(v)];
    let setup = &v.variant.setup;
    postures_view(setup, s.seed, setup.config.trials, path(s))
}

fn setup_figure(v: &VariantResult) -> Result<String, figures::FigureError> {
    let paths = path(&v.seeds[representative_seed(v)]);
    let mid = paths.trained.postures.len() / 2;
    setup_view(&v.variant.setup, &paths.trained.postures[mid])
}

/// Fig. 9 and the viewer of one run of `new-5dof`: its representative seed
/// ([`representative_seed`]) trained again, the same run, with snapshots (the suite keeps no
/// maps): fig. 9's trials and the viewer's ([`runs::snapshots::default_trials`]).
pub(crate) fn unfolding_run(results: &Results) -> Result<(Figure, String), Error> {
    let v = results.get(&NEW_5DOF)?;
    let stored = &v.seeds[representative_seed(v)];
    let (setup, seed) = (&v.variant.setup, stored.seed);
    let trials = setup.config.trials;
    let fig = unfolding_trials(trials);
    let mut at = runs::snapshots::default_trials(trials);
    at.extend(&fig);
    at.sort_unstable();
    at.dedup();
    let (run, file) =
        runs::snapshots::train(setup, v.variant.params.clone(), seed, trials, at, &|_| {})
            .map_err(|source| Error::Learner {
                context: format!("{NEW_5DOF}: seed {seed} again, with snapshots"),
                source,
            })?;
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    debug_assert!(
        same(&run.errors, &stored.errors) && run.errors.len() == stored.errors.len(),
        "the run trained again is the run"
    );
    let svg = runs::snapshots::unfolding_figure(setup, &file, &fig)?;
    let figure = Figure {
        file: runs::snapshots::FIGURE,
        caption: format!(
            "Fig. 9: the lattice unfolding of {NEW_5DOF}'s median seed (seed {seed}): the \
             neurons' w with their lattice lines in both camera images, and the end points of \
             their gross moves in side and top view, at trials {}.",
            fig.iter()
                .map(|&t| crate::format::thousands(t))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        svg,
    };
    let viewer = runs::viewer::html(setup, &file, &run.errors, &run.errors_gross)?;
    Ok((figure, viewer))
}

/// The redundancy suite.
pub struct Redundancy;

impl Suite for Redundancy {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "redundancy"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        needs()
    }
    fn claim_rows(&self) -> &'static [Row] {
        CLAIMS
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let mut parts = Parts::with_claims(ctx, claims)?;
        parts.fig2_panel = Some(fig2_panel(ctx.paper)?);
        parts.figures = figures(ctx.paper)?;
        // Fig. 9 and the viewer: the median seed of the paper's 5-joint variant, again.
        let (fig9, viewer) = unfolding_run(ctx.paper)?;
        parts.figures.push(fig9);
        write_bytes(&ctx.out.join(runs::viewer::FILE), viewer.as_bytes())?;
        write_postures(&ctx.out.join("postures.csv"), ctx.paper.get(&NEW_5DOF)?)?;
        Ok(parts)
    }
}

/// `postures.csv`: the posture paths (Fig. 3) of every seed of a variant that measured them.
pub(crate) fn write_postures(path: &Path, v: &VariantResult) -> Result<(), Error> {
    let n = v.variant.setup.arm.joint_count();
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        let mut header: Vec<String> = ["seed", "stage", "k", "x", "y", "z", "error"]
            .map(String::from)
            .to_vec();
        header.extend((0..n).map(|j| format!("theta_{j}")));
        csv.write_record(&header)?;
        for s in &v.seeds {
            let Some(paths) = &s.paths else { continue };
            for (stage, p) in [
                ("initial", &paths.initial),
                ("trained", &paths.trained),
                ("pseudo_inverse", &paths.pseudo_inverse),
            ] {
                for (k, ((x, e), theta)) in
                    p.targets.iter().zip(&p.errors).zip(&p.postures).enumerate()
                {
                    let mut row = vec![
                        s.seed.to_string(),
                        stage.into(),
                        k.to_string(),
                        x.x.to_string(),
                        x.y.to_string(),
                        x.z.to_string(),
                        e.to_string(),
                    ];
                    row.extend(theta.iter().map(f64::to_string));
                    csv.write_record(&row)?;
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}
