//! Every number README.md and docs/*.md quote from a run is recomputed here, so that a stale
//! number fails the suite (docs/verification.md, "Checked numbers").
//!
//! A checked number is written after a marker, `<!-- check: RUN EXPR -->NUMBER`:
//! * `RUN` is a scenario of `scenarios/` by its file stem, optionally with changes after `@`,
//!   comma-separated: `200s` (duration), `tb1ms` (`t_b_s = 0.001`), `pcoff` (no PC);
//! * `EXPR` is computed on that run's `summary.json` (as `launcher sim` writes it, less the
//!   wall time and the invocation): paths like `pc.periods_active`, `energy.min_per_dof[3]`,
//!   `min(energy.min_per_dof)`, `sum(energy.true_final_per_dof[3:6])`, numbers, and `* / + -`
//!   left to right; `extra.last_above_band_s` is the last time any of the four error norms was
//!   at or above `converged_ratio` of its initial value;
//! * `NUMBER` (`3 735`, `-2.51`, `7.9e-6`, `−9.8`) must equal the computed value rounded to
//!   the last digit the number shows.
//!
//! Each run is made once, however many numbers it feeds, in process on virtual time.

use scenario::{ScenarioFile, Setup};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// README.md and every docs/*.md page, with their names.
fn pages() -> Vec<(String, String)> {
    let mut v = vec![(
        "README.md".to_string(),
        std::fs::read_to_string(repo().join("README.md")).expect("README.md"),
    )];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .expect("docs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    for p in docs {
        let name = format!(
            "docs/{}",
            p.file_name().unwrap_or_default().to_string_lossy()
        );
        v.push((name, std::fs::read_to_string(&p).expect("page")));
    }
    v
}

/// One checked number: where, which run, what to compute, what the page says.
#[derive(Debug)]
struct Check {
    at: String,
    run: String,
    expr: String,
    shown: String,
}

const OPEN: &str = "<!-- check: ";
const CLOSE: &str = " -->";

fn checks() -> Vec<Check> {
    let mut out = Vec::new();
    for (page, text) in pages() {
        for (n, line) in text.lines().enumerate() {
            let mut rest = line;
            while let Some(i) = rest.find(OPEN) {
                let after = &rest[i + OPEN.len()..];
                let j = after
                    .find(CLOSE)
                    .unwrap_or_else(|| panic!("{page}:{}: marker not closed", n + 1));
                let spec = after[..j].trim();
                let (run, expr) = spec
                    .split_once(' ')
                    .unwrap_or_else(|| panic!("{page}:{}: `{spec}`: RUN EXPR", n + 1));
                let tail = &after[j + CLOSE.len()..];
                let shown = number_prefix(tail);
                assert!(
                    !shown.is_empty(),
                    "{page}:{}: no number after the marker `{spec}`",
                    n + 1
                );
                out.push(Check {
                    at: format!("{page}:{}", n + 1),
                    run: run.to_string(),
                    expr: expr.trim().to_string(),
                    shown: shown.to_string(),
                });
                rest = tail;
            }
        }
    }
    out
}

/// The number at the start of `s`: sign, digits (groups of three after a space), decimals,
/// exponent.
fn number_prefix(s: &str) -> &str {
    let b: Vec<char> = s.chars().collect();
    let mut k = 0;
    if matches!(b.first(), Some('-' | '−' | '+')) {
        k = 1;
    }
    let digits = |k: &mut usize| {
        let s = *k;
        while b.get(*k).is_some_and(char::is_ascii_digit) {
            *k += 1;
        }
        *k > s
    };
    if !digits(&mut k) {
        return "";
    }
    // Thousands: " ddd" not followed by another digit or a decimal point of a new number.
    while b.get(k) == Some(&' ')
        && (1..=3).all(|d| b.get(k + d).is_some_and(char::is_ascii_digit))
        && !b
            .get(k + 4)
            .is_some_and(|c| c.is_ascii_digit() || *c == '.')
    {
        k += 4;
    }
    if b.get(k) == Some(&'.') && b.get(k + 1).is_some_and(char::is_ascii_digit) {
        k += 1;
        digits(&mut k);
    }
    if b.get(k) == Some(&'e') {
        let mut e = k + 1;
        if matches!(b.get(e), Some('-' | '+')) {
            e += 1;
        }
        if digits(&mut e) {
            k = e;
        }
    }
    let bytes: usize = b[..k].iter().map(|c| c.len_utf8()).sum();
    &s[..bytes]
}

/// The value a page shows and the place of its last digit (a power of ten).
fn parse_shown(shown: &str) -> (f64, f64) {
    let t: String = shown.replace('−', "-").replace(' ', "");
    let (mantissa, exp) = match t.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i32>().expect("exponent")),
        None => (t.clone(), 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let value: f64 = t.parse().expect("number");
    (value, 10f64.powi(exp - decimals))
}

/// A run's summary as JSON, with the extra figures.
fn run(spec: &str) -> Value {
    let (name, changes) = spec.split_once('@').unwrap_or((spec, ""));
    let path = repo().join(format!("scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{spec}: {e}"));
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    for c in changes.split(',').filter(|c| !c.is_empty()) {
        match c {
            "tb1ms" => file.t_b_s = 0.001,
            "pcoff" => file.passivity.enabled = false,
            d if d.ends_with('s') => {
                file.duration_s = d[..d.len() - 1]
                    .parse()
                    .unwrap_or_else(|_| panic!("{spec}: `{c}`"));
            }
            other => panic!("{spec}: unknown change `{other}`"),
        }
    }
    let setup = Setup::new(file, &path).expect("scenario loads");
    let band = setup.verdict().converged_ratio;
    let mut b = sim::SummaryBuilder::for_setup(&setup);
    let mut initial: Option<[f64; 4]> = None;
    let mut last_above = 0.0f64;
    let outcome = sim::run(&setup, |t| {
        b.add(t);
        let now = [
            t.base_err.pos.norm(),
            t.base_err.angle,
            t.ee_err.pos.norm(),
            t.ee_err.angle,
        ];
        let i0 = *initial.get_or_insert(now);
        if (0..4).any(|i| now[i] >= band * i0[i]) {
            last_above = t.state.t_s;
        }
        Ok::<(), ()>(())
    })
    .expect("no sink errors");
    let end = sim::RunEnd {
        failure: sim::Failure::from_safe_events(&outcome.safe_events),
        ..sim::RunEnd::from(outcome.trip)
    };
    let s = b.finish(setup.name(), setup.verdict(), end, 0.0);
    let mut v = serde_json::to_value(&s).expect("json");
    v["extra"] = serde_json::json!({ "last_above_band_s": last_above });
    v
}

/// `path`, `path[i]`, `path[a:b]` in `v`: a number or an array of numbers.
fn lookup(v: &Value, path: &str) -> Vec<f64> {
    let (path, index) = match path.split_once('[') {
        Some((p, i)) => (p, Some(i.trim_end_matches(']'))),
        None => (path, None),
    };
    let mut at = v;
    for key in path.split('.') {
        at = &at[key];
    }
    let all: Vec<f64> = match at {
        Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect(),
        x => vec![
            x.as_f64()
                .unwrap_or_else(|| panic!("`{path}` is not a number: {x}")),
        ],
    };
    match index {
        None => all,
        Some(i) => match i.split_once(':') {
            Some((a, b)) => {
                all[a.parse::<usize>().expect("a")..b.parse::<usize>().expect("b")].to_vec()
            }
            None => vec![all[i.parse::<usize>().expect("index")]],
        },
    }
}

fn term(v: &Value, t: &str) -> f64 {
    if let Ok(x) = t.parse::<f64>() {
        return x;
    }
    for (f, op) in [
        ("min(", f64::min as fn(f64, f64) -> f64),
        ("max(", f64::max),
        ("sum(", |a, b| a + b),
    ] {
        if let Some(inner) = t.strip_prefix(f) {
            let xs = lookup(v, inner.trim_end_matches(')'));
            return xs.into_iter().reduce(op).expect("not empty");
        }
    }
    let xs = lookup(v, t);
    assert_eq!(xs.len(), 1, "`{t}` is an array: aggregate it");
    xs[0]
}

/// `EXPR`: terms and `* / + -`, left to right (spaces around the operators).
fn eval(v: &Value, expr: &str) -> f64 {
    let mut words = expr.split_whitespace();
    let mut x = term(v, words.next().expect("a term"));
    while let Some(op) = words.next() {
        let y = term(v, words.next().expect("a term after an operator"));
        x = match op {
            "*" => x * y,
            "/" => x / y,
            "+" => x + y,
            "-" => x - y,
            o => panic!("operator `{o}`"),
        };
    }
    x
}

#[test]
fn the_number_parser_reads_what_the_pages_write() {
    assert_eq!(number_prefix("3 735 of 60 000"), "3 735");
    assert_eq!(number_prefix("−2.51 J"), "−2.51");
    assert_eq!(number_prefix("7.9e-6 m / 0.12"), "7.9e-6");
    assert_eq!(number_prefix("22.0 s"), "22.0");
    assert_eq!(number_prefix(" 1"), "");
    assert_eq!(parse_shown("3 735"), (3735.0, 1.0));
    let (v, p) = parse_shown("7.9e-6");
    assert!((v - 7.9e-6).abs() < 1e-20 && (p - 1e-7).abs() < 1e-20);
}

#[test]
fn every_checked_number_is_what_its_run_computes() {
    let checks = checks();
    // The pages quote dozens of computed numbers; a parser that found none would pass
    // vacuously.
    assert!(
        checks.len() >= 40,
        "only {} checked numbers found",
        checks.len()
    );
    let runs: Vec<String> = {
        let mut r: Vec<String> = checks.iter().map(|c| c.run.clone()).collect();
        r.sort();
        r.dedup();
        r
    };
    // Two at a time: the suite's other tests share the two cores.
    let mut results: BTreeMap<String, Value> = BTreeMap::new();
    for pair in runs.chunks(2) {
        std::thread::scope(|s| {
            let hs: Vec<_> = pair
                .iter()
                .map(|r| (r.clone(), s.spawn(move || run(r))))
                .collect();
            for (r, h) in hs {
                results.insert(r, h.join().expect("run"));
            }
        });
    }
    let mut wrong = Vec::new();
    for c in &checks {
        let x = eval(&results[&c.run], &c.expr);
        let (shown, place) = parse_shown(&c.shown);
        let ok = x.is_finite() && (x / place).round() == (shown / place).round();
        if !ok {
            wrong.push(format!(
                "{}: `{} {}` is {x:e}, the page says {}",
                c.at, c.run, c.expr, c.shown
            ));
        }
    }
    eprintln!("{} numbers checked over {} runs", checks.len(), runs.len());
    assert!(wrong.is_empty(), "stale numbers:\n{}", wrong.join("\n"));
}
