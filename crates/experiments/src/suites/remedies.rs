//! The remedy candidates (that every seed may learn): the paper's 5-joint setup learnt with each
//! candidate remedy of `visuomotor::Remedies`, on the development seeds `100 .. 100 + N`, never
//! on the reported ones. No claims: the report's candidate table shows every candidate tried,
//! in the order it was added, including those that did worse, and the one chosen for
//! `configs/robust-5dof.toml`. The table was first made, seeds 100..149, by the study example
//! this suite replaces; the order of the list records which candidates were added after which
//! table (comments below).

use std::fmt::Write;
use std::path::Path;

use visuomotor::{Exploration, Probe, Remedies, Rule};

use super::{Context, Parts, Suite};
use crate::Error;
use crate::catalogue::{FIVE_JOINT_CONFIG, ROBUST_CONFIG, landmarks, load};
use crate::format::{level, pct};
use crate::study::{FIRST_DEVELOPMENT_SEED, Results, SeedSet, Variant, VariantId};
use runs::files::write_atomic;
use runs::measure::{FINAL_WINDOW, LEVEL, error_at, final_error};
use runs::stats::Spread;

/// The suite's name in output files.
pub const NAME: &str = "remedies";

/// The variant of candidate `name`: `remedy-<name>`.
pub(crate) fn candidate_variant(name: &str) -> VariantId {
    VariantId::made(format!("remedy-{name}"))
}

/// The candidates: a name and the remedies (`None` is the paper's rule), in four rounds. Round 1
/// is fixed a priori from the prototype's leads; each later round is chosen on the table of the
/// rounds before it, on the development seeds 100..150 only: the noisy remedies blow `A` up on
/// some seeds within the first 500 trials (null-space noise of the redundant arm: `|dv|` tiny for
/// a sizeable `dtheta`), hence the damping of eq. (3); a trust region of 0.1 rad cuts needed
/// corrections, hence 0.3.
pub fn candidates() -> Vec<(&'static str, Option<Remedies>)> {
    let explore = |sigma, until, sigma_final| Remedies {
        exploration: Some(Exploration {
            from: 0,
            sigma,
            until,
            sigma_final,
        }),
        ..Remedies::default()
    };
    let probe = |sigma, until| Remedies {
        probe: Some(Probe {
            from: 0,
            sigma,
            until,
        }),
        ..Remedies::default()
    };
    let damped = |r: Remedies, d| Remedies {
        damping: Some(d),
        ..r
    };
    let late = |mut r: Remedies, from| {
        if let Some(e) = &mut r.exploration {
            e.from = from;
        }
        if let Some(p) = &mut r.probe {
            p.from = from;
        }
        r
    };
    vec![
        ("baseline", None),
        (
            "step-0.5",
            Some(Remedies {
                step: Some(0.5),
                ..Remedies::default()
            }),
        ),
        ("explore-0.03-off5000", Some(explore(0.03, 5000, None))),
        (
            "explore-0.03-decay0.003",
            Some(explore(0.03, 10_000, Some(0.003))),
        ),
        ("probe-0.03", Some(probe(0.03, None))),
        ("probe-0.03-off5000", Some(probe(0.03, Some(5000)))),
        ("probe-0", Some(probe(0.0, None))),
        (
            "trust-0.1",
            Some(Remedies {
                max_fine_move: Some(0.1),
                ..Remedies::default()
            }),
        ),
        // Round 2 (see above).
        (
            "trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..Remedies::default()
            }),
        ),
        ("damp-0.01", Some(damped(Remedies::default(), 0.01))),
        (
            "explore-0.03-off5000-damp-0.003",
            Some(damped(explore(0.03, 5000, None), 0.003)),
        ),
        (
            "explore-0.03-off5000-damp-0.01",
            Some(damped(explore(0.03, 5000, None), 0.01)),
        ),
        (
            "probe-0.03-damp-0.003",
            Some(damped(probe(0.03, None), 0.003)),
        ),
        (
            "probe-0.03-damp-0.01",
            Some(damped(probe(0.03, None), 0.01)),
        ),
        // Round 3: noise only once the map has unfolded.
        (
            "explore-0.03-1000..5000",
            Some(late(explore(0.03, 5000, None), 1000)),
        ),
        (
            "explore-0.03-1000..5000-damp-0.01",
            Some(late(damped(explore(0.03, 5000, None), 0.01), 1000)),
        ),
        (
            "probe-0.03-from1000-damp-0.01",
            Some(late(damped(probe(0.03, None), 0.01), 1000)),
        ), // Round 4: around the best so far.
        (
            "explore-0.03-off5000-damp-0.03",
            Some(damped(explore(0.03, 5000, None), 0.03)),
        ),
        (
            "explore-0.03-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 5000, None), 0.01)
            }),
        ), // Sensitivity of the last one: half and double the noise, noise off at 3000 or 8000.
        (
            "explore-0.015-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.015, 5000, None), 0.01)
            }),
        ),
        (
            "explore-0.06-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.06, 5000, None), 0.01)
            }),
        ),
        (
            "explore-0.03-off3000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 3000, None), 0.01)
            }),
        ),
        (
            "explore-0.03-off8000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 8000, None), 0.01)
            }),
        ), // Noise only after trial 250, so that the error at 200 is the paper's rule's (claim C1).
        (
            "explore-0.03-250..5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..late(damped(explore(0.03, 5000, None), 0.01), 250)
            }),
        ), // Added for cameras that see depth poorly (docs/close-cameras.md, chosen there on
        // seeds 100..139): the last-but-five with the retinal input whitened.
        (
            "explore-0.03-off5000-damp-0.01-trust-0.3-whiten",
            Some(Remedies {
                max_fine_move: Some(0.3),
                whiten: true,
                ..damped(explore(0.03, 5000, None), 0.01)
            }),
        ),
    ]
}

/// The suite's variants: one per candidate, on the development seeds, without learning curves
/// in the curve file (`candidates.csv` holds what the table is computed from).
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    Ok(candidates()
        .into_iter()
        .map(|(name, remedies)| {
            let mut v = Variant::with_rule(NAME, candidate_variant(name), &five, Rule::New)
                .with_remedies(remedies);
            v.change = format!("learning.remedies: candidate {name}");
            v.seeds = SeedSet::Development;
            v.curves = false;
            v
        })
        .collect())
}

/// The variants the suite reads: all of its own.
pub fn needs() -> Vec<VariantId> {
    candidates()
        .into_iter()
        .map(|(name, _)| candidate_variant(name))
        .collect()
}

/// The candidate `robust` equals, if any (the chosen one).
fn chosen(robust: Option<&Remedies>) -> Option<&'static str> {
    let robust = robust?;
    candidates()
        .into_iter()
        .find(|(_, r)| r.as_ref() == Some(robust))
        .map(|(name, _)| name)
}

/// The candidate table: per candidate, seeds below 1%, the final error, the errors at the
/// landmarks and the probe moves per trial.
pub fn report(results: &Results, robust: Option<&Remedies>) -> Result<String, Error> {
    let mut s = String::new();
    let level = level();
    let chosen = chosen(robust);
    let _ = writeln!(
        s,
        "## Remedy candidates (development seeds)
"
    );
    let first = results.get(&needs()[0])?;
    let seeds = first.seeds.len() as u64;
    let _ = writeln!(
        s,
        "Every candidate remedy tried, on `{FIVE_JOINT_CONFIG}`, development seeds {}..{} \
         (never the reported seeds), in the order they were added (the first eight fixed before \
         any result; the suite's source says after which table each other one came). Final \
         error: the mean of a seed's last {FINAL_WINDOW} trials; median [10%, 90%] over seeds. \
         {}\n",
        FIRST_DEVELOPMENT_SEED,
        FIRST_DEVELOPMENT_SEED + seeds - 1,
        match chosen {
            Some(name) => format!("**Bold**: the candidate `{ROBUST_CONFIG}` uses ({name})."),
            None => format!("No candidate is the remedies of `{ROBUST_CONFIG}`."),
        }
    );
    let (early, late) = (landmarks::EARLY, landmarks::LATE);
    let _ = writeln!(
        s,
        "| candidate | seeds below {level} | final error | mean final error | error at {late} | error at {early} | probe moves per trial |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (name, _) in candidates() {
        let r = results.get(&candidate_variant(name))?;
        let f = r.final_errors();
        let spread = Spread::of(&f);
        let probes: u64 = r.seeds.iter().map(|x| x.stats.probe_moves).sum();
        let learnt: u64 = r.seeds.iter().map(|x| x.stats.trials).sum();
        let mark = if Some(name) == chosen { "**" } else { "" };
        let _ = writeln!(
            s,
            "| {mark}{name}{mark} | {}/{} | {} [{}, {}] | {} | {} | {} | {:.2} |",
            f.iter().filter(|&&e| e < LEVEL).count(),
            f.len(),
            pct(spread.median),
            pct(spread.p10),
            pct(spread.p90),
            pct(spread.mean),
            pct(Spread::of(&r.errors_at(late)).median),
            pct(Spread::of(&r.errors_at(early)).median),
            probes as f64 / learnt.max(1) as f64
        );
    }
    Ok(s)
}

/// The remedy candidates' suite.
pub(crate) struct RemedyCandidates;

impl Suite for RemedyCandidates {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "remedies"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        needs()
    }
    fn judged_twice(&self) -> bool {
        false
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        write_candidates(&ctx.out.join("candidates.csv"), ctx.paper, &needs())?;
        Ok(Parts {
            section: Some(report(ctx.paper, ctx.robust_remedies)?),
            ..Parts::default()
        })
    }
}

/// `candidates.csv`: per remedy candidate and development seed, the numbers of the report's
/// candidate table.
pub(crate) fn write_candidates(
    path: &Path,
    results: &Results,
    ids: &[VariantId],
) -> Result<(), Error> {
    let rows = ids
        .iter()
        .map(|id| results.get(id))
        .collect::<Result<Vec<_>, _>>()?;
    let (early, late) = (landmarks::EARLY, landmarks::LATE);
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "variant".to_string(),
            "seed".into(),
            "final_error".into(),
            format!("error_{late}"),
            format!("error_{early}"),
            "trials".into(),
            "probe_moves".into(),
        ])?;
        for r in rows {
            for s in &r.seeds {
                csv.write_record([
                    r.variant.id.to_string(),
                    s.seed.to_string(),
                    final_error(&s.errors).to_string(),
                    error_at(&s.errors, late).to_string(),
                    error_at(&s.errors, early).to_string(),
                    s.stats.trials.to_string(),
                    s.stats.probe_moves.to_string(),
                ])?;
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}
