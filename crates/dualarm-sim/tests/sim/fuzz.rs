//! A seeded, deterministic fuzz of the scenario loader and of the model loaders (DH tables and
//! URDF), on mutations of the shipped files: deleted keys and elements, wrong types, the numbers
//! 0, -1, NaN, ±inf, ±1e308, 5e-324, long, short and empty lists, swapped links.
//!
//! Every mutant must either be refused with an error that names its file and (for TOML) the key,
//! or load into something whose use is entirely finite: a scenario whose whole run has a finite
//! summary (or stops with a named error), a chain whose kinematics are finite. Nothing may panic.
//! The model loaders are fuzzed here rather than in the core crate's tests so that one mutation
//! engine serves the TOML of both.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use dualarm::kinematics::KinematicsData;
use dualarm::model::{dh, urdf, ChainSelection, ModelError, SerialChain};
use dualarm::random::Rng;
use dualarm_sim::scenario::{Scenario, ScenarioError};
use dualarm_sim::sim::Simulation;
use toml::{Table, Value};

use crate::scenario_files::{root, shipped};

/// Mutants per kind of file; the seed of each is its index, so a failure names the mutant to
/// replay. `DUALARM_FUZZ_SCALE=N` runs N times as many (a deeper search by hand; CI runs these).
const SCENARIO_MUTANTS: u64 = 1500;
const DH_MUTANTS: u64 = 1000;
const URDF_MUTANTS: u64 = 1000;

fn count(base: u64) -> u64 {
    let scale = std::env::var("DUALARM_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(1);
    base * scale.max(1)
}

const NUMBERS: [f64; 9] = [
    0.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -1e308,
    5e-324,
    -5e-324,
];

fn below(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n.max(1) as u64) as usize
}

fn pick<'a, T>(rng: &mut Rng, items: &'a [T]) -> &'a T {
    &items[below(rng, items.len())]
}

/// A key or an index on the way to a value.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

/// Every path below `value`, with whether it leads to a number.
fn paths(value: &Value, prefix: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, bool)>) {
    let mut visit = |step: Step, v: &Value, prefix: &mut Vec<Step>| {
        prefix.push(step);
        let number = matches!(v, Value::Float(_) | Value::Integer(_));
        out.push((prefix.clone(), number));
        paths(v, prefix, out);
        prefix.pop();
    };
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                visit(Step::Key(k.clone()), v, prefix);
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                visit(Step::Index(i), v, prefix);
            }
        }
        _ => {}
    }
}

/// The parent container of `path` and the last step.
fn parent<'a>(root: &'a mut Value, path: &[Step]) -> Option<(&'a mut Value, Step)> {
    let (last, init) = path.split_last()?;
    let mut v = root;
    for s in init {
        v = match (s, v) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some((v, last.clone()))
}

fn describe(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// One random mutation of a TOML document; returns what it did.
fn mutate_toml(doc: &mut Value, rng: &mut Rng) -> String {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    let numeric: Vec<&Vec<Step>> = all.iter().filter(|(_, n)| *n).map(|(p, _)| p).collect();
    // Half the mutations hit a number: most of the schema is numbers.
    let path = if !numeric.is_empty() && rng.next_u64() % 2 == 0 {
        (*pick(rng, &numeric)).clone()
    } else {
        pick(rng, &all).0.clone()
    };
    let what = describe(&path);
    let Some((container, last)) = parent(doc, &path) else {
        return "nothing".into();
    };
    let current = get(container, &last)
        .cloned()
        .unwrap_or(Value::Boolean(false));
    let replacement = match below(rng, 12) {
        0 => {
            remove(container, &last);
            return format!("deleted {what}");
        }
        1 => pick(
            rng,
            &[
                Value::String("x".into()),
                Value::Boolean(true),
                Value::Table(Table::new()),
                Value::Array(Vec::new()),
            ],
        )
        .clone(),
        2 => Value::Integer(*pick(rng, &[0, -1, i64::MAX, i64::MIN])),
        3 => match current {
            // A long list: every entry fifty times.
            Value::Array(a) if !a.is_empty() => {
                Value::Array(a.iter().cycle().take(a.len() * 50).cloned().collect())
            }
            Value::Array(_) => Value::Array(vec![Value::Float(1.0); 100]),
            other => Value::Array(vec![other; 3]),
        },
        4 => match current {
            // A short list, or an empty one.
            Value::Array(mut a) => {
                a.pop();
                if rng.next_u64() % 2 == 0 {
                    a.clear();
                }
                Value::Array(a)
            }
            other => Value::Array(vec![other]),
        },
        // A plausible value: the number scaled or negated, so that more mutants run.
        5 | 6 => match current {
            Value::Float(x) => Value::Float(x * pick(rng, &[0.5, 2.0, -1.0, 10.0, 1e3])),
            Value::Integer(x) => Value::Integer(x.saturating_mul(*pick(rng, &[2, -1, 10]))),
            other => other,
        },
        _ => Value::Float(*pick(rng, &NUMBERS)),
    };
    let shown = replacement.to_string();
    set(container, &last, replacement);
    format!("{what} = {}", shown.chars().take(60).collect::<String>())
}

fn get<'a>(container: &'a Value, step: &Step) -> Option<&'a Value> {
    match (step, container) {
        (Step::Key(k), Value::Table(t)) => t.get(k),
        (Step::Index(i), Value::Array(a)) => a.get(*i),
        _ => None,
    }
}

fn set(container: &mut Value, step: &Step, value: Value) {
    match (step, container) {
        (Step::Key(k), Value::Table(t)) => {
            t.insert(k.clone(), value);
        }
        (Step::Index(i), Value::Array(a)) if *i < a.len() => a[*i] = value,
        _ => {}
    }
}

fn remove(container: &mut Value, step: &Step) {
    match (step, container) {
        (Step::Key(k), Value::Table(t)) => {
            t.remove(k);
        }
        (Step::Index(i), Value::Array(a)) if *i < a.len() => {
            a.remove(*i);
        }
        _ => {}
    }
}

/// A shipped scenario, shortened to 200 control periods (its claims are not run).
fn short_scenario(file: &Path) -> Value {
    let text = std::fs::read_to_string(file).unwrap();
    let mut doc: Value = Value::Table(toml::from_str(&text).unwrap());
    let period = doc["period_s"].as_float().unwrap();
    doc.as_table_mut()
        .unwrap()
        .insert("duration_s".into(), Value::Float(200.0 * period));
    doc
}

fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!("panicked on {what}"),
    }
}

#[test]
fn mutated_scenarios_are_refused_by_name_or_run_finite() {
    let files = shipped();
    let bases: Vec<(PathBuf, Value)> = files
        .iter()
        .map(|f| (f.clone(), short_scenario(f)))
        .collect();
    let (mut refused, mut ran, mut diverged) = (0, 0, 0);
    let mutants = count(SCENARIO_MUTANTS);
    for seed in 0..mutants {
        let mut rng = Rng::new(seed);
        let (file, base) = pick(&mut rng, &bases);
        let mut doc = base.clone();
        let count = if rng.next_u64() % 3 == 0 {
            2 + below(&mut rng, 2)
        } else {
            1
        };
        let mutations: Vec<String> = (0..count)
            .map(|_| mutate_toml(&mut doc, &mut rng))
            .collect();
        let what = format!(
            "scenario mutant {seed} of {}: {mutations:?}",
            file.display()
        );
        let text = toml::to_string(&doc).unwrap();
        match no_panic(&what, || Scenario::parse(&text, file)) {
            Err(e) => {
                refused += 1;
                let message = e.to_string();
                if std::env::var("FUZZ_DEBUG").is_ok() {
                    eprintln!("{what}\n  -> {message}");
                }
                let stem = file.file_name().unwrap().to_string_lossy();
                assert!(message.contains(&*stem), "{what}: {message}");
                if !matches!(e, ScenarioError::Io { .. }) {
                    let key = e.key().unwrap_or_default();
                    assert!(
                        !key.is_empty() && message.contains(key),
                        "{what}: {message}"
                    );
                }
            }
            Ok(scenario) => {
                ran += 1;
                assert!(
                    scenario.steps <= dualarm_sim::scenario::ranges::DEFAULT_MAX_STEPS,
                    "{what}: {} steps",
                    scenario.steps
                );
                // The whole run, or (for the few mutants that lengthen it) its first 20 000 steps.
                let summary = no_panic(&what, || {
                    let mut sim = Simulation::new(&scenario).unwrap_or_else(|e| panic!("{e}"));
                    let mut steps = 0;
                    while steps < 20_000 && sim.step().is_some() {
                        steps += 1;
                    }
                    match sim.divergence() {
                        Some(d) => Err(d.to_string()),
                        None => Ok(sim.summary()),
                    }
                });
                match summary {
                    Ok(summary) => {
                        assert_eq!(summary.first_non_finite(), None, "{what}: {summary:?}")
                    }
                    Err(divergence) => {
                        diverged += 1;
                        if std::env::var("FUZZ_DEBUG").is_ok() {
                            eprintln!("{what}\n  diverged: {divergence}");
                        }
                        assert!(divergence.contains("step"), "{what}: {divergence}")
                    }
                }
            }
        }
    }
    if std::env::var("FUZZ_DEBUG").is_ok() {
        eprintln!("{refused} refused, {ran} ran, {diverged} of them diverged");
    }
    // The fuzz exercises both outcomes.
    assert!(
        refused > mutants / 4 && ran > mutants / 10,
        "{refused} refused, {ran} ran"
    );
}

/// The chain's kinematics at its zero and at random joint values inside its ranges are finite.
fn assert_finite_kinematics(chain: &SerialChain, rng: &mut Rng, what: &str) {
    assert!(
        chain.dof() >= 1 && chain.dof() <= dualarm::range::MAX_JOINTS,
        "{what}"
    );
    let mut data = KinematicsData::new(chain);
    for trial in 0..3 {
        let q: Vec<f64> = chain
            .ranges()
            .map(|r| {
                let u = if trial == 0 { 0.5 } else { rng.uniform_open0() };
                if r.lower.is_finite() && r.upper.is_finite() {
                    r.lower + u * (r.upper - r.lower)
                } else {
                    (u - 0.5) * 2.0 * std::f64::consts::PI
                }
            })
            .collect();
        data.update(chain, &q)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let pose = data.base_from_tool();
        assert!(
            dualarm::spatial::pose_is_finite(pose)
                && data.jacobian_in_base().iter().all(|v| v.is_finite()),
            "{what}: at {q:?}"
        );
    }
}

fn assert_named(e: &ModelError, file: &str, what: &str) {
    let message = e.to_string();
    let named = match e {
        ModelError::NoMovableJoint { model } | ModelError::Invalid { model, .. } => {
            message.contains(model.as_str())
        }
        _ => message.contains(file),
    };
    assert!(
        named && message.len() > file.len() + 10,
        "{what}: {message}"
    );
}

#[test]
fn mutated_dh_tables_are_refused_by_name_or_finite() {
    let files: Vec<PathBuf> = [
        "planar3r.toml",
        "lwr4plus.toml",
        "lwr4plus_modified.toml",
        "jaco2_j2n6s300.toml",
    ]
    .iter()
    .map(|f| root().join("models").join(f))
    .collect();
    let bases: Vec<Value> = files
        .iter()
        .map(|f| Value::Table(toml::from_str(&std::fs::read_to_string(f).unwrap()).unwrap()))
        .collect();
    let mut refused = 0;
    let mutants = count(DH_MUTANTS);
    for seed in 0..mutants {
        let mut rng = Rng::new(1 << 40 | seed);
        let i = below(&mut rng, files.len());
        let mut doc = bases[i].clone();
        let mutations: Vec<String> = (0..1 + below(&mut rng, 3))
            .map(|_| mutate_toml(&mut doc, &mut rng))
            .collect();
        let what = format!("DH mutant {seed} of {}: {mutations:?}", files[i].display());
        let text = toml::to_string(&doc).unwrap();
        match no_panic(&what, || dh::parse_dh_toml(&text, Path::new("fuzz.toml"))) {
            Err(e) => {
                refused += 1;
                assert_named(&e, "fuzz.toml", &what);
                if let ModelError::Toml { key, message, .. } = &e {
                    assert!(!key.is_empty() && !message.is_empty(), "{what}: {e}");
                }
            }
            Ok(chain) => no_panic(&what, || assert_finite_kinematics(&chain, &mut rng, &what)),
        }
    }
    assert!(refused > mutants / 4, "{refused} refused");
}

/// One random mutation of a URDF document's text; returns what it did.
fn mutate_urdf(text: &mut String, rng: &mut Rng) -> String {
    match below(rng, 6) {
        // An attribute's value: its numbers replaced, or the value emptied, or junk.
        0..=2 => {
            let starts: Vec<usize> = text.match_indices("=\"").map(|(i, _)| i + 2).collect();
            let start = *pick(rng, &starts);
            let end = start + text[start..].find('"').unwrap_or(0);
            let old = text[start..end].to_string();
            let new = match below(rng, 5) {
                0 => String::new(),
                1 => "x".to_string(),
                2 => format!("{old} {old}"),
                _ => old
                    .split_whitespace()
                    .map(|token| {
                        if token.parse::<f64>().is_ok() && rng.next_u64() % 2 == 0 {
                            pick(
                                rng,
                                &["0", "-1", "NaN", "inf", "-inf", "1e308", "-1e308", "5e-324"],
                            )
                            .to_string()
                        } else {
                            token.to_string()
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(" "),
            };
            text.replace_range(start..end, &new);
            format!("'{old}' -> '{new}'")
        }
        // An element deleted or doubled.
        3 | 4 => {
            let elements: Vec<(usize, usize)> =
                ["<joint ", "<link ", "<limit ", "<axis ", "<origin "]
                    .iter()
                    .flat_map(|open| {
                        text.match_indices(open).map(|(i, _)| {
                            let close = if *open == "<joint " { "</joint>" } else { ">" };
                            let end = text[i..]
                                .find(close)
                                .map_or(text.len(), |e| i + e + close.len());
                            (i, end)
                        })
                    })
                    .collect();
            let (start, end) = *pick(rng, &elements);
            let element = text[start..end].to_string();
            if rng.next_u64() % 2 == 0 {
                text.replace_range(start..end, "");
                format!("deleted {}", element.chars().take(40).collect::<String>())
            } else {
                text.insert_str(end, &element);
                format!("doubled {}", element.chars().take(40).collect::<String>())
            }
        }
        // A joint turned around: parent and child swapped (cycles, two parents).
        _ => {
            let joints: Vec<usize> = text
                .match_indices("<parent link=\"")
                .map(|(i, _)| i)
                .collect();
            let at = *pick(rng, &joints);
            let parent_start = at + "<parent link=\"".len();
            let parent_end = parent_start + text[parent_start..].find('"').unwrap_or(0);
            let Some(child_at) = text[parent_end..].find("<child link=\"") else {
                return "nothing".into();
            };
            let child_start = parent_end + child_at + "<child link=\"".len();
            let child_end = child_start + text[child_start..].find('"').unwrap_or(0);
            let (p, c) = (
                text[parent_start..parent_end].to_string(),
                text[child_start..child_end].to_string(),
            );
            text.replace_range(child_start..child_end, &p);
            text.replace_range(parent_start..parent_end, &c);
            format!("swapped {p} and {c}")
        }
    }
}

#[test]
fn mutated_urdfs_are_refused_by_name_or_finite() {
    let files: Vec<PathBuf> = ["planar3r.urdf", "lwr4plus.urdf", "jaco2_j2n6s300.urdf"]
        .iter()
        .map(|f| root().join("models").join(f))
        .collect();
    let bases: Vec<String> = files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect();
    let mut refused = 0;
    let mutants = count(URDF_MUTANTS);
    for seed in 0..mutants {
        let mut rng = Rng::new(2 << 40 | seed);
        let i = below(&mut rng, files.len());
        let mut text = bases[i].clone();
        let mutations: Vec<String> = (0..1 + below(&mut rng, 3))
            .map(|_| mutate_urdf(&mut text, &mut rng))
            .collect();
        let what = format!(
            "URDF mutant {seed} of {}: {mutations:?}",
            files[i].display()
        );
        // The default chain, and one between two links named in the file.
        let links: Vec<String> = text
            .match_indices("<link name=\"")
            .filter_map(|(at, m)| {
                let rest = &text[at + m.len()..];
                rest.find('"').map(|e| rest[..e].to_string())
            })
            .collect();
        let chosen = ChainSelection {
            base_link: links.first().cloned(),
            tip_link: links.get(below(&mut rng, links.len())).cloned(),
        };
        for selection in [ChainSelection::default(), chosen] {
            match no_panic(&what, || {
                urdf::parse_urdf(&text, Path::new("fuzz.urdf"), &selection)
            }) {
                Err(e) => {
                    refused += 1;
                    assert_named(&e, "fuzz.urdf", &what);
                }
                Ok(chain) => no_panic(&what, || assert_finite_kinematics(&chain, &mut rng, &what)),
            }
        }
    }
    assert!(refused > mutants / 4, "{refused} refused");
}
