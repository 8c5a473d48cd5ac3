//! A config's TOML to its types, with errors a person can act on: a syntax error with its line;
//! a type error with the field's path (`serde_path_to_error` over a value tree, so that the
//! error stays typed) and line; an unknown field or variant with the nearest accepted name.

use serde::de::DeserializeOwned;
use serde_path_to_error::Segment;
use serde_value::DeserializerError;
use toml::de::{DeTable, DeValue};

/// Why a text is not a config: the parser's own error, kept whole.
#[derive(Debug)]
pub enum ParseProblem {
    /// The text is not TOML.
    Syntax(toml::de::Error),
    /// The text is TOML, but a field does not fit the config's types.
    Field {
        /// The field at fault, dotted with `[i]` for array items (`learning.eps.final`).
        path: String,
        /// What serde found there.
        error: DeserializerError,
    },
}

/// Parses `text` into `T`; on failure, a one-line message (line, field, what is wrong, the
/// nearest accepted name) and the problem itself.
pub(super) fn parse<T: DeserializeOwned>(text: &str) -> Result<T, (String, ParseProblem)> {
    let value: serde_value::Value = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|span| line_of(text, span.start));
        let message = located(line, None, e.message().trim());
        (message, ParseProblem::Syntax(e))
    })?;
    let de = serde_value::ValueDeserializer::<DeserializerError>::new(value);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let segments: Vec<Segment> = e.path().iter().cloned().collect();
        let path = e.path().to_string();
        let error = e.into_inner();
        let field = (!segments.is_empty()).then_some(path.as_str());
        let line = line_of_path(text, &segments);
        // serde's own wording of the error ("unknown field `x`, expected one of ...").
        let mut message = located(
            line,
            field,
            &error.to_error::<serde::de::value::Error>().to_string(),
        );
        if let DeserializerError::UnknownField(given, accepted)
        | DeserializerError::UnknownVariant(given, accepted) = &error
        {
            let accepted: Vec<String> = accepted.iter().map(|s| (*s).to_owned()).collect();
            if let Some(near) = nearest(given, &accepted) {
                message.push_str(&format!("; did you mean `{near}`?"));
            }
        }
        (message, ParseProblem::Field { path, error })
    })
}

fn located(line: Option<usize>, field: Option<&str>, message: &str) -> String {
    let mut out = String::new();
    if let Some(line) = line {
        out.push_str(&format!("line {line}: "));
    }
    if let Some(field) = field {
        out.push_str(field);
        out.push_str(": ");
    }
    out.push_str(message);
    out
}

/// The 1-based line of byte `at`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// The line of the deepest part of `path` that the text has (the unknown key itself, or the
/// table a missing field belongs in); None at the top level.
fn line_of_path(text: &str, path: &[Segment]) -> Option<usize> {
    let root = DeValue::Table(DeTable::parse(text).ok()?.into_inner());
    let mut value = &root;
    let mut at = None;
    for segment in path {
        let next = match (segment, value) {
            (Segment::Map { key }, DeValue::Table(t)) => t
                .iter()
                .find(|(k, _)| k.get_ref() == key)
                .map(|(k, v)| (k.span(), v.get_ref())),
            (Segment::Seq { index }, DeValue::Array(a)) => {
                a.get(*index).map(|v| (v.span(), v.get_ref()))
            }
            _ => None,
        };
        let Some((span, v)) = next else { break };
        at = Some(span.start);
        value = v;
    }
    at.map(|at| line_of(text, at))
}

/// The accepted name closest to `given`, if it is close: at most 1 edit for names up to 4
/// characters, 2 up to 8, 3 beyond (a transposition counts as one edit); failing that, the one
/// accepted name `given` (2 characters or more) is the start of.
pub fn nearest(given: &str, accepted: &[String]) -> Option<String> {
    let prefix_of = || {
        let mut hits = accepted
            .iter()
            .filter(|a| given.chars().count() >= 2 && a.starts_with(given));
        match (hits.next(), hits.next()) {
            (Some(a), None) => Some(a.clone()),
            _ => None,
        }
    };
    let (best, d) = accepted
        .iter()
        .map(|a| (a, edit_distance(&given.to_lowercase(), &a.to_lowercase())))
        .min_by_key(|&(_, d)| d)?;
    let allowed = match given.chars().count() {
        0..=4 => 1,
        5..=8 => 2,
        _ => 3,
    };
    (d <= allowed).then(|| best.clone()).or_else(prefix_of)
}

/// The optimal-string-alignment distance: insertions, deletions, substitutions and adjacent
/// transpositions (`lenght` is one edit from `length`).
pub fn edit_distance(a: &str, b: &str) -> usize {
    strsim::osa_distance(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        a: u32,
        b: Inner,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        c: Vec<f64>,
        length: Option<f64>,
    }

    #[test]
    fn edit_distance_counts_transpositions_once() {
        assert_eq!(edit_distance("lenght", "length"), 1);
        assert_eq!(edit_distance("trails", "trials"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn nearest_only_when_close() {
        let names: Vec<String> = ["trials", "name", "arm"].map(String::from).to_vec();
        assert_eq!(nearest("trails", &names).as_deref(), Some("trials"));
        assert_eq!(nearest("Name", &names).as_deref(), Some("name"));
        assert_eq!(nearest("zzzzzz", &names), None);
        assert_eq!(nearest("x", &[]), None);
        let tool: Vec<String> = ["at_trial", "extra_fraction"].map(String::from).to_vec();
        assert_eq!(nearest("at", &tool).as_deref(), Some("at_trial"));
        assert_eq!(nearest("a", &tool), None);
    }

    #[test]
    fn errors_name_the_line_the_field_and_the_nearest_name() {
        let (m, p) = parse::<Outer>("a = 1\n[b]\nc = [1.0, \"x\"]\n").unwrap_err();
        assert_eq!(
            m,
            "line 3: b.c[1]: invalid type: string \"x\", expected f64"
        );
        assert!(matches!(p, ParseProblem::Field { path, .. } if path == "b.c[1]"));
        let (m, p) = parse::<Outer>("a = 1\n[b]\nc = []\nlenght = 2.0\n").unwrap_err();
        assert!(
            m.starts_with("line 4: b.lenght: unknown field `lenght`"),
            "{m}"
        );
        assert!(m.ends_with("; did you mean `length`?"), "{m}");
        assert!(matches!(
            p,
            ParseProblem::Field {
                error: DeserializerError::UnknownField(..),
                ..
            }
        ));
        let (m, _) = parse::<Outer>("a = 1\n[b]\n").unwrap_err();
        assert_eq!(m, "line 2: b: missing field `c`");
        let (m, p) = parse::<Outer>("a = 1\n[b\n").unwrap_err();
        assert!(m.starts_with("line 2: "), "{m}");
        assert!(matches!(p, ParseProblem::Syntax(_)));
    }
}
