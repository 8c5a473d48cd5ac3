//! The tool-pickup suite: the 5-joint arm's last link grows at the config's `tool.at_trial`
//! (the paper's trial 7000), new vs old rule. Claims C4 and C5; Fig. 2's second panel.

use std::path::Path;

use visuomotor::Rule;

use super::{Context, Parts, Suite, curve_panel};
use crate::Error;
use crate::catalogue::{NEW_TOOL, OLD_TOOL, TOOL_CONFIG, load};
use crate::claims::{Claim, Direction, Row, claim};
use crate::measures::{Pickup, pickup, pickup_windows};
use crate::study::{Results, SeedResult, Variant, VariantId, VariantResult};
use figures::CurvePanel;

/// The suite's name in output files.
pub const NAME: &str = "tool_pickup";

/// The suite's variants.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let tool = load(configs, TOOL_CONFIG)?;
    if tool.config.tool.is_none() {
        return Err(Error::MissingTable {
            file: TOOL_CONFIG.into(),
            table: "tool",
        });
    }
    Ok(vec![
        Variant::with_rule(NAME, NEW_TOOL, &tool, Rule::New),
        Variant::with_rule(NAME, OLD_TOOL, &tool, Rule::Old),
    ])
}

/// The variants the suite reads.
pub fn needs() -> Vec<VariantId> {
    vec![NEW_TOOL, OLD_TOOL]
}

/// The pickup of a variant of this suite (checked when the variants are made).
fn tool_of(v: &VariantResult) -> runs::config::ToolPickup {
    v.variant.setup.config.tool.expect("checked by variants()")
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("C4a", 3.0, Direction::AtMost),
    Row::median("C4b", 1000.0, Direction::AtMost),
    Row::median("C5", 2.0, Direction::AtLeast),
];

/// C4 (jump, recovery) and C5, from the new and the old rule.
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    use pickup_windows::{BASELINE, JUMP, RECOVERED, RECOVERY};
    let (new, old) = (results.get(&NEW_TOOL)?, results.get(&OLD_TOOL)?);
    let tool = tool_of(new);
    let at = tool.at_trial as usize;
    let p = |s: &SeedResult| -> Pickup { pickup(&s.errors, at) };
    Ok(vec![
        claim(
            CLAIMS,
            "C4a",
            &format!(
                "tool pickup at trial {at} (+{}% of the arm's length): only a small increase in error",
                100.0 * tool.extra_fraction
            ),
            &format!(
                "mean error over trials {at}..{} / mean over {}..{}, new rule",
                at + JUMP - 1,
                at.saturating_sub(BASELINE),
                at - 1
            ),
            new.per_seed(|s| {
                let q = p(s);
                q.jump / q.baseline
            }),
        )?,
        claim(
            CLAIMS,
            "C4b",
            "tool pickup: the error rapidly returns to its baseline",
            &format!(
                "trials from {at} until the {RECOVERY}-trial mean starting there is <= {RECOVERED} x baseline, new rule"
            ),
            new.per_seed(|s| p(s).recovery),
        )?,
        claim(
            CLAIMS,
            "C5",
            "the new rule compensates the pickup, the old one cannot",
            "(jump - baseline) of the old rule / (jump - baseline) of the new rule (paired by seed)",
            old.seeds
                .iter()
                .zip(&new.seeds)
                .map(|(o, n)| {
                    let (po, pn) = (p(o), p(n));
                    let (jo, jn) = (po.jump - po.baseline, pn.jump - pn.baseline);
                    if jn <= 0.0 {
                        if jo > 0.0 { f64::INFINITY } else { f64::NAN }
                    } else {
                        jo / jn
                    }
                })
                .collect(),
        )?,
    ])
}

/// Fig. 2's panel: the learning curves through the pickup, marked.
pub(crate) fn fig2_panel(results: &Results) -> Result<CurvePanel, Error> {
    let at = tool_of(results.get(&NEW_TOOL)?).at_trial;
    curve_panel(
        "tool pickup",
        results,
        &needs(),
        0,
        vec![(at as f64, "tool pickup".into())],
    )
}

/// The tool-pickup suite.
pub struct ToolPickup;

impl Suite for ToolPickup {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "tool-pickup"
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
        Ok(parts)
    }
}
