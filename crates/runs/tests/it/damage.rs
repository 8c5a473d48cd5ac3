//! Random damage to valid configs (values, types, missing and extra keys, random bytes), for
//! the tests that feed damaged configs to the parser and to `vmc check`.
#![allow(dead_code)]

use proptest::prelude::*;
use toml::Value;

use super::common;

pub const BASES: [&str; 3] = ["redundant-5dof.toml", "three-link.toml", "tool-pickup.toml"];

#[derive(Clone, Debug)]
pub enum Seg {
    Key(String),
    Index(usize),
}

#[derive(Clone, Debug)]
pub enum Mutation {
    /// Replace the value at path number `at` (modulo the number of paths).
    Set(usize, Value),
    /// Remove it.
    Remove(usize),
    /// Add a key to table number `at` (the root included).
    Add(usize, String, Value),
    /// Edit the serialised text: (position, 0 insert / 1 delete / 2 replace, byte).
    Bytes(Vec<(usize, u8, u8)>),
}

fn paths(v: &Value, prefix: &[Seg], out: &mut Vec<Vec<Seg>>) {
    let mut child = |seg: Seg, v: &Value| {
        let mut p = prefix.to_vec();
        p.push(seg);
        out.push(p.clone());
        paths(v, &p, out);
    };
    match v {
        Value::Table(t) => t.iter().for_each(|(k, v)| child(Seg::Key(k.clone()), v)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, v)| child(Seg::Index(i), v)),
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, seg| match (seg, v) {
        (Seg::Key(k), Value::Table(t)) => t.get_mut(k),
        (Seg::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// Applies the mutations; the text to parse, or None where TOML cannot express the result.
pub fn mutate(base: &str, mutations: &[Mutation]) -> Option<Vec<u8>> {
    let mut root = Value::Table(common::config_table(base));
    let mut bytes = Vec::new();
    for m in mutations {
        let mut all = Vec::new();
        paths(&root, &[], &mut all);
        match m {
            Mutation::Set(at, value) => {
                let p = &all[at % all.len()];
                *get_mut(&mut root, p)? = value.clone();
            }
            Mutation::Remove(at) => {
                let p = &all[at % all.len()];
                let (last, parent) = p.split_last()?;
                match (last, get_mut(&mut root, parent)?) {
                    (Seg::Key(k), Value::Table(t)) => {
                        t.remove(k);
                    }
                    (Seg::Index(i), Value::Array(a)) => {
                        a.remove(*i);
                    }
                    _ => return None,
                }
            }
            Mutation::Add(at, key, value) => {
                let mut tables: Vec<Vec<Seg>> = vec![Vec::new()];
                tables
                    .extend(all.into_iter().filter(|p| {
                        matches!(get_mut(&mut root.clone(), p), Some(Value::Table(_)))
                    }));
                let p = &tables[at % tables.len()];
                if let Value::Table(t) = get_mut(&mut root, p)? {
                    t.insert(key.clone(), value.clone());
                }
            }
            Mutation::Bytes(_) => {}
        }
    }
    bytes.extend_from_slice(toml::to_string(&root).ok()?.as_bytes());
    for m in mutations {
        if let Mutation::Bytes(ops) = m {
            for &(pos, op, b) in ops {
                let at = pos % (bytes.len() + 1);
                match op % 3 {
                    0 => bytes.insert(at, b),
                    1 if at < bytes.len() => {
                        bytes.remove(at);
                    }
                    _ if at < bytes.len() => bytes[at] = b,
                    _ => {}
                }
            }
        }
    }
    Some(bytes)
}

fn value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any::<i64>().prop_map(Value::Integer),
        (-3i64..20_000).prop_map(Value::Integer),
        any::<f64>().prop_map(Value::Float),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(-0.0),
            Just(1e308),
            Just(-1e-308),
            Just(f64::MIN_POSITIVE),
        ]
        .prop_map(Value::Float),
        (-2.0f64..2.0).prop_map(Value::Float),
        "[a-z_ ]{0,8}".prop_map(Value::String),
        any::<bool>().prop_map(Value::Boolean),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,6}", inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "trails",
            "nmae",
            "focal_lenght",
            "link_length",
            "shap",
            "sigm",
            "at_trail",
            "Trials",
            "",
            "a b",
            "ü",
            "tool",
            "name",
            "joint_limits",
            "retina_half_size",
        ])
        .prop_map(String::from),
        "[a-z_]{1,10}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), value()).prop_map(|(a, v)| Mutation::Set(a, v)),
        2 => any::<usize>().prop_map(Mutation::Remove),
        2 => (any::<usize>(), key(), value()).prop_map(|(a, k, v)| Mutation::Add(a, k, v)),
        1 => prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..6)
            .prop_map(Mutation::Bytes),
    ]
}

pub fn plan() -> impl Strategy<Value = (usize, Vec<Mutation>)> {
    (0..BASES.len(), prop::collection::vec(mutation(), 1..4))
}
