//! `docs/scenario_keys.md` and `docs/scenario.schema.json` against the parser.
//!
//! The parser's keys are not listed here: they are read out of the parser itself. A probe
//! writes a scenario with a key `zz_probe` in a table and parses it; a table that refuses
//! unknown keys answers with every key it accepts (serde's "unknown field `zz_probe`, expected
//! one of ..."), a value of the wrong shape says what it expected ("expected f64", "an array of
//! length 3", the variants of an enum), and a missing key is named. So a key added to any
//! struct of the file, a variant added to an enum, a key made required or a default changed
//! makes this test fail until both documents say so; a key either document lists that the
//! parser refuses fails it too. The schema's numeric bounds are then tried on a valid scenario
//! (the paper's, and one per trajectory kind): a value just outside each bound is refused with an
//! error naming the key, the bound itself is not refused for that key.

#![allow(clippy::unwrap_used)]

use scenario::{ScenarioFile, Setup};
use serde_json::Value as Json;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

const PROBE: &str = "zz_probe";

/// One step of a key's path: a key of a table, the variant of an internally tagged table
/// (`kind = "..."`), or the elements of an array of tables.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Step {
    Key(String),
    Variant(String),
    Elem,
}

type KeyPath = Vec<Step>;

/// A key as the documents write it: `a.b`, `tracking.ee{slew}.axis`, `...waypoints[].t_s`.
fn name(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Variant(v) => write!(s, "{{{v}}}").unwrap(),
            Step::Elem => s.push_str("[]"),
        }
    }
    s
}

/// The key as an error of the scenario names it: variants dropped, the first element `[0]`.
fn error_key(path: &[Step]) -> String {
    name(path)
        .split('{')
        .map(|part| part.split_once('}').map_or(part, |(_, rest)| rest))
        .collect::<String>()
        .replace("[]", "[0]")
}

fn key(path: &[Step], k: &str) -> KeyPath {
    let mut p = path.to_vec();
    p.push(Step::Key(k.to_string()));
    p
}

/// What the parser wants at a key.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    /// A table with these keys.
    Table(Vec<String>),
    /// A table told apart by `kind`, with these variants.
    Tagged(Vec<String>),
    Number,
    Integer,
    Boolean,
    String,
    /// One of these strings.
    Enum(Vec<String>),
    /// An array: of exactly this length (`None`: any), of these elements.
    Array(Option<usize>, Box<Shape>),
}

impl Shape {
    /// The type column of `docs/scenario_keys.md`.
    fn doc_type(&self) -> String {
        match self {
            Shape::Number => "number".into(),
            Shape::Integer => "integer".into(),
            Shape::Boolean => "boolean".into(),
            Shape::String => "string".into(),
            Shape::Enum(v) => v
                .iter()
                .map(|s| format!("\"{s}\""))
                .collect::<Vec<_>>()
                .join(" | "),
            Shape::Array(n, e) => match n {
                Some(n) => format!("{}[{n}]", e.doc_type()),
                None => format!("{}[]", e.doc_type()),
            },
            Shape::Table(_) => "table".into(),
            Shape::Tagged(_) => "table".into(),
        }
    }

    fn is_table(&self) -> bool {
        matches!(self, Shape::Table(_) | Shape::Tagged(_))
    }
}

// ---- scenario text ------------------------------------------------------------------------

/// `v` as a TOML value on one line (inline tables), so that nothing depends on a writer.
fn write_value(v: &Value, out: &mut String) {
    match v {
        Value::String(s) => out.push_str(&serde_json::to_string(s).unwrap()),
        Value::Integer(i) => write!(out, "{i}").unwrap(),
        Value::Float(f) if f.is_nan() => out.push_str("nan"),
        Value::Float(f) if f.is_infinite() => out.push_str(if *f > 0.0 { "inf" } else { "-inf" }),
        Value::Float(f) => write!(out, "{f:?}").unwrap(),
        Value::Boolean(b) => write!(out, "{b}").unwrap(),
        Value::Datetime(d) => write!(out, "{d}").unwrap(),
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_value(x, out);
            }
            out.push(']');
        }
        Value::Table(t) => {
            out.push('{');
            for (i, (k, x)) in t.iter().enumerate() {
                out.push_str(if i > 0 { ", " } else { " " });
                write!(out, "{} = ", serde_json::to_string(k).unwrap()).unwrap();
                write_value(x, out);
            }
            out.push_str(if t.is_empty() { "}" } else { " }" });
        }
    }
}

/// A scenario file: one `key = value` line per top-level key.
fn text(doc: &Table) -> String {
    let mut out = String::new();
    for (k, v) in doc {
        write!(out, "{} = ", serde_json::to_string(k).unwrap()).unwrap();
        write_value(v, &mut out);
        out.push('\n');
    }
    out
}

/// `doc` with `value` at `path`, tables (and one-element arrays of tables) made on the way.
fn put(table: &mut Table, path: &[Step], value: Value) {
    match &path[0] {
        Step::Variant(v) => {
            table.insert("kind".into(), Value::String(v.clone()));
            if path.len() > 1 {
                put(table, &path[1..], value);
            }
        }
        Step::Elem => unreachable!("an element step follows a key"),
        Step::Key(k) if path.len() == 1 => {
            table.insert(k.clone(), value);
        }
        Step::Key(k) if path[1] == Step::Elem => {
            let entry = table
                .entry(k.clone())
                .or_insert_with(|| Value::Array(vec![]));
            if !matches!(entry, Value::Array(a) if !a.is_empty()) {
                *entry = Value::Array(vec![Value::Table(Table::new())]);
            }
            let Value::Array(a) = entry else {
                unreachable!()
            };
            if path.len() == 2 {
                a[0] = value;
            } else {
                if !a[0].is_table() {
                    a[0] = Value::Table(Table::new());
                }
                put(a[0].as_table_mut().unwrap(), &path[2..], value);
            }
        }
        Step::Key(k) => {
            let entry = table
                .entry(k.clone())
                .or_insert_with(|| Value::Table(Table::new()));
            if !entry.is_table() {
                *entry = Value::Table(Table::new());
            }
            put(entry.as_table_mut().unwrap(), &path[1..], value);
        }
    }
}

fn with(doc: &Table, path: &[Step], value: Value) -> Table {
    let mut d = doc.clone();
    put(&mut d, path, value);
    d
}

fn probe_table() -> Value {
    let mut t = Table::new();
    t.insert(PROBE.into(), Value::Integer(1));
    Value::Table(t)
}

/// The parser's answer to `doc`: the scenario, or the last line of its message.
fn parse(doc: &Table) -> Result<ScenarioFile, String> {
    ScenarioFile::parse(&text(doc), Path::new("probe.toml")).map_err(|e| {
        let m = e.to_string();
        m.lines().last().unwrap_or_default().trim().to_string()
    })
}

/// The backquoted names after `expected` in a serde message.
fn expected_names(msg: &str) -> Vec<String> {
    let Some((_, list)) = msg.split_once("expected ") else {
        return vec![];
    };
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

// ---- the parser's keys ---------------------------------------------------------------------

/// What the parser wants at `path`, from its answer to a table `{ zz_probe = 1 }` there.
fn shape(path: &[Step]) -> Shape {
    let msg = match parse(&with(&Table::new(), path, probe_table())) {
        Ok(_) => panic!("`{}` accepts an unknown key", name(path)),
        Err(m) => m,
    };
    shape_from(path, &msg, &|| {
        let element = Value::Array(vec![probe_table()]);
        match parse(&with(&Table::new(), path, element)) {
            Ok(_) => panic!("`{}`: an array accepts an unknown key", name(path)),
            Err(m) => m,
        }
    })
}

fn shape_from(path: &[Step], msg: &str, element: &dyn Fn() -> String) -> Shape {
    if msg.starts_with(&format!("unknown field `{PROBE}`")) {
        return Shape::Table(expected_names(msg));
    }
    if msg.starts_with("missing field `kind`") {
        let msg = parse(&with(
            &Table::new(),
            &key(path, "kind"),
            Value::String(PROBE.into()),
        ))
        .expect_err("unknown kind refused");
        assert!(msg.starts_with("unknown variant"), "{}: {msg}", name(path));
        return Shape::Tagged(expected_names(&msg));
    }
    if msg.starts_with(&format!("unknown variant `{PROBE}`")) {
        return Shape::Enum(expected_names(msg));
    }
    let Some(what) = msg.strip_prefix("invalid type: map, expected ") else {
        panic!(
            "`{}`: unexpected answer `{msg}` (a table that does not refuse unknown keys, \
             `deny_unknown_fields`, answers a probe with what it misses)",
            name(path)
        );
    };
    let array = |n| {
        let m = element();
        let e = shape_from(path, &m, &|| panic!("`{}`: nested arrays", name(path)));
        Shape::Array(n, Box::new(e))
    };
    match what {
        "f64" => Shape::Number,
        "u32" | "u64" => Shape::Integer,
        "a boolean" => Shape::Boolean,
        "a string" | "path string" | "socket address" => Shape::String,
        "a sequence" => array(None),
        w => match w.strip_prefix("an array of length ") {
            Some(n) => array(Some(n.parse().expect("length"))),
            None => panic!("`{}`: unknown type `{w}`", name(path)),
        },
    }
}

/// Every key the parser accepts, with its shape: the tables walked from the top. Tables appear
/// too (their shape says so); the documents list the leaves.
fn parser_keys() -> BTreeMap<KeyPath, Shape> {
    let mut out = BTreeMap::new();
    let top = match parse(&with(&Table::new(), &key(&[], PROBE), Value::Integer(1))) {
        Err(m) => shape_from(&[], &m, &|| unreachable!()),
        Ok(_) => panic!("the top level accepts an unknown key"),
    };
    walk(&[], &top, &mut out);
    out
}

fn walk(path: &[Step], table: &Shape, out: &mut BTreeMap<KeyPath, Shape>) {
    let Shape::Table(fields) = table else {
        unreachable!()
    };
    for f in fields {
        let p = key(path, f);
        let s = shape(&p);
        match &s {
            Shape::Table(_) => walk(&p, &s, out),
            Shape::Tagged(variants) => {
                out.insert(key(&p, "kind"), Shape::Enum(variants.clone()));
                for v in variants {
                    let mut pv = p.clone();
                    pv.push(Step::Variant(v.clone()));
                    let msg = parse(&with(&Table::new(), &key(&pv, PROBE), Value::Integer(1)))
                        .expect_err("unknown key refused");
                    walk(&pv, &shape_from(&pv, &msg, &|| unreachable!()), out);
                }
            }
            Shape::Array(None, e) if e.is_table() => {
                let mut pe = p.clone();
                pe.push(Step::Elem);
                walk(&pe, e, out);
            }
            _ => {}
        }
        out.insert(p, s);
    }
}

/// A value of `shape` the parser takes (not necessarily one the checks after it take).
fn sample(shape: &Shape) -> Value {
    match shape {
        Shape::Number => Value::Float(1.0),
        Shape::Integer => Value::Integer(1),
        Shape::Boolean => Value::Boolean(true),
        Shape::String => Value::String("127.0.0.1:1".into()),
        Shape::Enum(v) => Value::String(v[0].clone()),
        Shape::Array(n, e) => Value::Array(vec![sample(e); n.unwrap_or(1)]),
        Shape::Table(_) | Shape::Tagged(_) => Value::Table(Table::new()),
    }
}

/// The smallest document the parser takes with the table at `at` present: every key it says
/// is missing is added (a sample value), and recorded in `required` under its table. A message
/// names a missing key but not its table; the innermost table still missing one is told first,
/// and the tables are completed inside out, so it is the table being completed.
fn complete(
    doc: &mut Table,
    at: &[Step],
    keys: &BTreeMap<KeyPath, Shape>,
    required: &mut BTreeSet<KeyPath>,
) {
    loop {
        let msg = match parse(doc) {
            Ok(_) => return,
            Err(m) => m,
        };
        let Some(rest) = msg.strip_prefix("missing field `") else {
            return;
        };
        let missing = rest.split('`').next().unwrap_or_default();
        let p = key(at, missing);
        let Some(s) = keys.get(&p) else {
            return; // the enclosing table's
        };
        required.insert(p.clone());
        put(doc, &p, sample(s));
        match s {
            Shape::Table(_) => complete(doc, &p, keys, required),
            Shape::Array(None, e) if e.is_table() => {
                let mut pe = p.clone();
                pe.push(Step::Elem);
                complete(doc, &pe, keys, required);
            }
            _ => {}
        }
    }
}

/// The parser's required keys, and a document per trajectory kind from which every default is
/// read (the one without a trajectory is the first).
fn required_and_minimal(
    keys: &BTreeMap<KeyPath, Shape>,
) -> (BTreeSet<KeyPath>, Vec<(Option<KeyPath>, Table)>) {
    let mut required = BTreeSet::new();
    let mut doc = Table::new();
    complete(&mut doc, &[], keys, &mut required);
    parse(&doc).expect("the completed document parses");
    let mut docs = vec![(None, doc.clone())];
    for (p, s) in keys {
        if let Shape::Tagged(variants) = s {
            for v in variants {
                let mut pv = p.clone();
                pv.push(Step::Variant(v.clone()));
                let mut d = with(&doc, &pv, Value::Table(Table::new()));
                complete(&mut d, &pv, keys, &mut required);
                parse(&d).unwrap_or_else(|m| panic!("{}: {m}", name(&pv)));
                docs.push((Some(pv), d));
            }
        }
    }
    (required, docs)
}

/// The value at `path` of the parser's scenario, written back (`None`: not written, i.e. no
/// default).
fn lookup<'a>(v: &'a Value, path: &[Step]) -> Option<&'a Value> {
    let mut cur = v;
    for step in path {
        cur = match step {
            Step::Key(k) => cur.as_table()?.get(k)?,
            Step::Variant(_) => cur,
            Step::Elem => cur.as_array()?.first()?,
        };
    }
    Some(cur)
}

/// Whether `path` lies inside the variant `variant` (or `variant` is none and it lies in none).
fn in_variant(path: &[Step], variant: Option<&KeyPath>) -> bool {
    match variant {
        None => !path.iter().any(|s| matches!(s, Step::Variant(_))),
        Some(v) => path.starts_with(v),
    }
}

/// The parser's default of every key that has one, written as TOML values.
fn parser_defaults(
    keys: &BTreeMap<KeyPath, Shape>,
    docs: &[(Option<KeyPath>, Table)],
) -> BTreeMap<KeyPath, Value> {
    let mut out = BTreeMap::new();
    for (variant, doc) in docs {
        let file = parse(doc).expect("parses");
        let written = Value::try_from(&file).expect("serialises");
        for (p, s) in keys {
            if s.is_table()
                || !in_variant(p, variant.as_ref())
                || p.last() == Some(&Step::Key("kind".into()))
            {
                continue;
            }
            if let Some(v) = lookup(&written, p) {
                out.insert(p.clone(), v.clone());
            }
        }
    }
    out
}

// ---- the documents -------------------------------------------------------------------------

fn docs_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs")
}

/// A row of the key reference.
#[derive(Debug)]
struct DocRow {
    ty: String,
    unit: String,
    default: String,
    range: String,
    equation: String,
}

/// The cells of a Markdown table row, `\|` kept as `|` inside a cell.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    let mut out = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().unwrap().push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            c => out.last_mut().unwrap().push(c),
        }
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

fn unquote(cell: &str) -> &str {
    cell.trim().trim_start_matches('`').trim_end_matches('`')
}

/// `docs/scenario_keys.md`: every row, its placeholders (`<channel>`) expanded by the
/// definitions the page gives (a line `` `<name>`: `a`, `b`, ... ``).
fn doc_rows() -> BTreeMap<String, DocRow> {
    let page = std::fs::read_to_string(docs_dir().join("scenario_keys.md")).expect("read keys");
    let mut placeholders: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for line in page.lines() {
        if let Some(rest) = line.strip_prefix("Placeholder `<") {
            let (ph, values) = rest.split_once(">`").expect("placeholder line");
            let values = values.split('`').skip(1).step_by(2).map(str::to_string);
            placeholders.insert(format!("<{ph}>"), values.collect());
        }
    }
    let mut rows = BTreeMap::new();
    for line in page.lines().filter(|l| l.starts_with("| `")) {
        let c = cells(line);
        assert_eq!(c.len(), 7, "a key row has 7 cells: {line}");
        let mut names = vec![unquote(&c[0]).to_string()];
        for (ph, values) in &placeholders {
            names = names
                .into_iter()
                .flat_map(|n| {
                    if n.contains(ph.as_str()) {
                        values.iter().map(|v| n.replace(ph.as_str(), v)).collect()
                    } else {
                        vec![n]
                    }
                })
                .collect();
        }
        for n in names {
            assert!(!n.contains('<'), "undefined placeholder in `{n}`");
            let row = DocRow {
                ty: unquote(&c[1]).to_string(),
                unit: c[2].clone(),
                default: c[3].clone(),
                range: c[4].clone(),
                equation: c[5].clone(),
            };
            assert!(rows.insert(n.clone(), row).is_none(), "`{n}` listed twice");
        }
    }
    rows
}

fn schema() -> Json {
    let text =
        std::fs::read_to_string(docs_dir().join("scenario.schema.json")).expect("read schema");
    serde_json::from_str(&text).expect("the schema is JSON")
}

/// `#/$defs/...` resolved.
fn resolve<'a>(root: &'a Json, node: &'a Json) -> &'a Json {
    match node.get("$ref").and_then(Json::as_str) {
        Some(r) => {
            let name = r.strip_prefix("#/$defs/").expect("local $ref");
            resolve(root, &root["$defs"][name])
        }
        None => node,
    }
}

/// What the schema says of one leaf key, and the `required` lists of its tables.
#[derive(Debug, Default)]
struct Schema {
    leaves: BTreeMap<String, Json>,
    required: BTreeSet<String>,
    /// Tables whose keys are closed (`additionalProperties: false`).
    closed: BTreeSet<String>,
    tables: BTreeSet<String>,
}

fn walk_schema(root: &Json, node: &Json, path: &KeyPath, out: &mut Schema) {
    let node = resolve(root, node);
    if let Some(branches) = node.get("oneOf").and_then(Json::as_array)
        && branches
            .iter()
            .any(|b| resolve(root, b).get("properties").is_some())
    {
        let mut kinds = vec![];
        for b in branches {
            let b = resolve(root, b);
            let kind = b["properties"]["kind"]["const"]
                .as_str()
                .expect("a variant has `kind` as a const")
                .to_string();
            kinds.push(Json::String(kind.clone()));
            let mut pv = path.clone();
            pv.push(Step::Variant(kind));
            walk_table(root, b, &pv, out, true);
        }
        out.leaves.insert(
            name(&key(path, "kind")),
            serde_json::json!({ "enum": kinds }),
        );
        return;
    }
    walk_table(root, node, path, out, false);
}

fn walk_table(root: &Json, node: &Json, path: &KeyPath, out: &mut Schema, tagged: bool) {
    out.tables.insert(name(path));
    if node.get("additionalProperties") == Some(&Json::Bool(false)) {
        out.closed.insert(name(path));
    }
    for r in node["required"].as_array().into_iter().flatten() {
        let r = r.as_str().expect("a name");
        if !(tagged && r == "kind") {
            out.required.insert(name(&key(path, r)));
        }
    }
    let props = node["properties"].as_object().expect("properties");
    for (k, v) in props {
        if tagged && k == "kind" {
            continue;
        }
        let p = key(path, k);
        let v = resolve(root, v);
        let items = v.get("items").map(|i| resolve(root, i));
        if v.get("properties").is_some() || v.get("oneOf").is_some() {
            walk_schema(root, v, &p, out);
        } else if let Some(items) = items.filter(|i| i.get("properties").is_some()) {
            let mut pe = p.clone();
            pe.push(Step::Elem);
            walk_schema(root, items, &pe, out);
        } else {
            out.leaves.insert(name(&p), v.clone());
        }
    }
}

/// A leaf of the schema as a [`Shape`].
fn schema_shape(root: &Json, v: &Json) -> Option<Shape> {
    let v = resolve(root, v);
    if let Some(e) = v.get("enum").and_then(Json::as_array) {
        return Some(Shape::Enum(
            e.iter()
                .map(|x| x.as_str().unwrap_or("?").to_string())
                .collect(),
        ));
    }
    Some(match v.get("type")?.as_str()? {
        "number" => Shape::Number,
        "integer" => Shape::Integer,
        "boolean" => Shape::Boolean,
        "string" => Shape::String,
        "array" => {
            let n = v.get("minItems").and_then(Json::as_u64);
            let m = v.get("maxItems").and_then(Json::as_u64);
            let len = match (n, m) {
                (Some(n), Some(m)) if n == m => Some(n as usize),
                (_, None) => None,
                _ => return None,
            };
            Shape::Array(len, Box::new(schema_shape(root, v.get("items")?)?))
        }
        _ => return None,
    })
}

/// A TOML value and a JSON one mean the same (numbers as f64).
fn same(t: &Value, j: &Json) -> bool {
    match (t, j) {
        (Value::Float(a), _) => j.as_f64() == Some(*a),
        (Value::Integer(a), _) => j.as_f64() == Some(*a as f64),
        (Value::String(a), Json::String(b)) => a == b,
        (Value::Boolean(a), Json::Bool(b)) => a == b,
        (Value::Array(a), Json::Array(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same(x, y))
        }
        _ => false,
    }
}

/// Two TOML values mean the same (integers and floats alike).
fn same_toml(a: &Value, b: &Value) -> bool {
    let num = |v: &Value| match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match (a, b) {
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_toml(p, q))
        }
        _ => match (num(a), num(b)) {
            (Some(x), Some(y)) => x == y,
            _ => a == b,
        },
    }
}

/// A default cell of the key reference as a TOML value (`None`: `required` or `none`).
fn doc_default(cell: &str) -> Option<Value> {
    let c = unquote(cell);
    if c == "required" || c == "none" {
        return None;
    }
    let t: Table = toml::from_str(&format!("v = {c}"))
        .unwrap_or_else(|e| panic!("default `{c}` is not a TOML value: {e}"));
    t.get("v").cloned()
}

// ---- the test ------------------------------------------------------------------------------

#[test]
fn every_key_the_parser_accepts_is_in_both_documents_and_no_other() {
    let keys = parser_keys();
    let leaves: BTreeMap<String, &Shape> = keys
        .iter()
        .filter(|(_, s)| !s.is_table() && !matches!(s, Shape::Array(None, e) if e.is_table()))
        .map(|(p, s)| (name(p), s))
        .collect();
    // The probe itself: the walk must find the keys a scenario is written with.
    for k in [
        "t_m_s",
        "initial.q_rad",
        "bridge.bridge_addr",
        "channels.pc_to_base.delay_s",
    ] {
        assert!(leaves.contains_key(k), "the walk missed `{k}`: {leaves:?}");
    }
    let rows = doc_rows();
    let root = schema();
    let mut s = Schema::default();
    walk_schema(&root, &root, &vec![], &mut s);

    let mut problems = vec![];
    let doc_keys: BTreeSet<&String> = rows.keys().collect();
    let schema_keys: BTreeSet<&String> = s.leaves.keys().collect();
    let parser: BTreeSet<&String> = leaves.keys().collect();
    for k in parser.difference(&doc_keys) {
        problems.push(format!(
            "`{k}`: accepted by the parser, missing from scenario_keys.md"
        ));
    }
    for k in doc_keys.difference(&parser) {
        problems.push(format!("`{k}`: in scenario_keys.md, refused by the parser"));
    }
    for k in parser.difference(&schema_keys) {
        problems.push(format!(
            "`{k}`: accepted by the parser, missing from the schema"
        ));
    }
    for k in schema_keys.difference(&parser) {
        problems.push(format!("`{k}`: in the schema, refused by the parser"));
    }
    // Types.
    for (k, shape) in &leaves {
        if let Some(row) = rows.get(k) {
            if row.ty != shape.doc_type() {
                problems.push(format!(
                    "`{k}`: scenario_keys.md says type `{}`, the parser wants `{}`",
                    row.ty,
                    shape.doc_type()
                ));
            }
            for (what, cell) in [
                ("unit", &row.unit),
                ("equation", &row.equation),
                ("range", &row.range),
            ] {
                if cell.is_empty() {
                    problems.push(format!("`{k}`: no {what} in scenario_keys.md"));
                }
            }
        }
        if let Some(v) = s.leaves.get(k.as_str()) {
            let ss = schema_shape(&root, v);
            if ss.as_ref() != Some(*shape) {
                problems.push(format!(
                    "`{k}`: the schema's type is {ss:?}, the parser wants {shape:?}"
                ));
            }
        }
    }
    // Every table of the schema closed, as every table of the parser is.
    for t in &s.tables {
        if !s.closed.contains(t) {
            problems.push(format!(
                "table `{t}` of the schema lacks additionalProperties: false"
            ));
        }
    }
    // Required keys and defaults.
    let (required, minimal) = required_and_minimal(&keys);
    let required_names: BTreeSet<String> = required.iter().map(|p| name(p)).collect();
    for k in required_names.symmetric_difference(&s.required) {
        let who = if required_names.contains(k) {
            "the parser requires it, the schema does not"
        } else {
            "the schema requires it, the parser does not"
        };
        problems.push(format!("`{k}`: {who}"));
    }
    let defaults = parser_defaults(&keys, &minimal);
    for (p, shape) in &keys {
        let k = name(p);
        if !leaves.contains_key(&k) {
            continue;
        }
        let parser_default = defaults.get(p).filter(|_| !required.contains(p));
        if let Some(row) = rows.get(&k) {
            let doc = doc_default(&row.default);
            let cell = unquote(&row.default);
            match (&doc, parser_default) {
                (None, None) => {
                    let want = if required.contains(p) {
                        "required"
                    } else {
                        "none"
                    };
                    if cell != want
                        && !matches!(shape, Shape::Enum(_) if p.last() == Some(&Step::Key("kind".into())))
                    {
                        problems.push(format!("`{k}`: default cell `{cell}`, the parser: {want}"));
                    }
                }
                (Some(d), Some(v)) if same_toml(d, v) => {}
                (d, v) => problems.push(format!(
                    "`{k}`: scenario_keys.md's default {d:?}, the parser's {v:?}"
                )),
            }
        }
        if let Some(v) = s.leaves.get(&k) {
            match (v.get("default"), parser_default) {
                (None, None) => {}
                // JSON has no infinity: such a default is in the description only.
                (None, Some(Value::Float(f))) if !f.is_finite() => {}
                (Some(d), Some(t)) if same(t, d) => {}
                (d, t) => problems.push(format!(
                    "`{k}`: the schema's default {d:?}, the parser's {t:?}"
                )),
            }
        }
    }
    // The ranges of the page and of the schema are the same numbers.
    for (k, row) in &rows {
        if let Some(v) = s.leaves.get(k)
            && let Some(p) = range_problem(k, &row.range, resolve(&root, v))
        {
            problems.push(p);
        }
    }
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The bounds a schema leaf (or its array's items) sets: (lower, inclusive), (upper, inclusive).
type Bounds = (Option<(f64, bool)>, Option<(f64, bool)>);

fn bounds(v: &Json) -> Bounds {
    let v = v.get("items").unwrap_or(v);
    let get = |k: &str| v.get(k).and_then(Json::as_f64);
    let lower = get("minimum")
        .map(|m| (m, true))
        .or_else(|| get("exclusiveMinimum").map(|m| (m, false)));
    let upper = get("maximum")
        .map(|m| (m, true))
        .or_else(|| get("exclusiveMaximum").map(|m| (m, false)));
    (lower, upper)
}

/// The page's range cell opens with an interval (`[0, inf)`, `(0, 15]`) equal to the schema's
/// bounds, or is free text where the schema sets none.
fn range_problem(k: &str, cell: &str, v: &Json) -> Option<String> {
    let b = bounds(v);
    let c = unquote(cell.split(';').next().unwrap_or_default());
    let c = c.strip_suffix(" each").unwrap_or(c);
    let open = c.chars().next();
    if !matches!(open, Some('[' | '(')) {
        return (b != (None, None)).then(|| {
            format!(
                "`{k}`: the schema bounds it {b:?}, scenario_keys.md gives no interval (`{cell}`)"
            )
        });
    }
    let close = c.chars().last();
    let (lo, hi) = c[1..c.len() - 1].split_once(',')?;
    let num = |s: &str| -> Option<f64> {
        match s.trim() {
            // Unbounded, or bounded by the integer type alone (`2^32`).
            x if x.ends_with("inf") || x.starts_with("2^") => None,
            "pi" => Some(std::f64::consts::PI),
            "-pi" => Some(-std::f64::consts::PI),
            x => Some(x.parse().unwrap_or(f64::NAN)),
        }
    };
    let doc: Bounds = (
        num(lo).map(|x| (x, open == Some('['))),
        num(hi).map(|x| (x, close == Some(']'))),
    );
    (doc != b)
        .then(|| format!("`{k}`: scenario_keys.md's interval `{c}` is {doc:?}, the schema's {b:?}"))
}

// ---- the bounds against the checks ---------------------------------------------------------

fn paper() -> (PathBuf, Table) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml");
    let doc = toml::from_str(&std::fs::read_to_string(&path).expect("read")).expect("toml");
    (path, doc)
}

/// A valid trajectory of each kind, for `[tracking.ee]`.
fn trajectory(kind: &str) -> Value {
    let t = match kind {
        "min_jerk" => "kind = \"min_jerk\"\nduration_s = 5.0\ndisplacement_m = [0.05, 0.0, 0.0]",
        "slew" => "kind = \"slew\"\nduration_s = 5.0\naxis = [0.0, 0.0, 1.0]\nangle_rad = 0.1",
        "circle" => {
            "kind = \"circle\"\nramp_s = 1.0\ncenter_m = [0.05, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nperiod_s = 10.0"
        }
        "waypoints" => {
            "kind = \"waypoints\"\n[[waypoints]]\nt_s = 2.0\nposition_m = [0.05, 0.0, 0.0]"
        }
        k => panic!("no valid example of trajectory kind `{k}`: add one"),
    };
    Value::Table(toml::from_str(t).expect("trajectory"))
}

/// What `Setup::new` says of the paper scenario with `x` at `path` (an array's first entry:
/// the rest as the scenario has them, or 0).
fn check(path: &[Step], shape: &Shape, x: Value) -> Result<(), String> {
    let (file, mut doc) = paper();
    if let Some(Step::Variant(v)) = path.iter().find(|s| matches!(s, Step::Variant(_))) {
        put(
            &mut doc,
            &[Step::Key("tracking".into()), Step::Key("ee".into())],
            trajectory(v),
        );
    }
    let value = match shape {
        Shape::Array(Some(n), _) => {
            let existing = lookup(&Value::Table(doc.clone()), path).cloned();
            let mut a = match existing {
                Some(Value::Array(a)) => a,
                _ => vec![Value::Float(0.0); *n],
            };
            a[0] = x;
            Value::Array(a)
        }
        _ => x,
    };
    // `kd` and `damping_ratio` exclude each other; the paper scenario gives the ratio.
    if name(path) == "arm.kd" {
        doc["arm"]
            .as_table_mut()
            .expect("[arm]")
            .remove("damping_ratio");
    }
    put(&mut doc, path, value);
    let parsed = ScenarioFile::parse(&text(&doc), &file).map_err(|e| e.to_string())?;
    Setup::new(parsed, &file)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn the_schema_bounds_are_the_checks_bounds() {
    let root = schema();
    let mut s = Schema::default();
    walk_schema(&root, &root, &vec![], &mut s);
    let keys = parser_keys();
    let mut checked = 0;
    let mut problems = vec![];
    // The paper scenario itself passes (else every refusal below would prove nothing).
    check(
        &[Step::Key("name".into())],
        &Shape::String,
        Value::String("probe".into()),
    )
    .expect("valid");
    for (p, shape) in &keys {
        // One target of the trajectories stands for both.
        if matches!(p.get(1), Some(Step::Key(t)) if t == "base")
            && matches!(p.first(), Some(Step::Key(t)) if t == "tracking")
        {
            continue;
        }
        let Some(v) = s.leaves.get(&name(p)) else {
            continue;
        };
        let (lower, upper) = bounds(resolve(&root, v));
        let integer = matches!(shape, Shape::Integer)
            || matches!(shape, Shape::Array(_, e) if **e == Shape::Integer);
        let wrap = |x: f64| -> Value {
            if integer {
                Value::Integer(x as i64)
            } else {
                Value::Float(x)
            }
        };
        let key_named = format!("`{}", error_key(p));
        let step = |b: f64, down: bool| -> f64 {
            let d = if integer {
                1.0
            } else {
                1e-9 * b.abs().max(1.0)
            };
            if down { b - d } else { b + d }
        };
        for (bound, is_lower) in [(lower, true), (upper, false)] {
            let Some((b, inclusive)) = bound else {
                continue;
            };
            if integer && is_lower && b <= 0.0 {
                continue; // the type refuses negative numbers
            }
            let outside = if inclusive { step(b, is_lower) } else { b };
            match check(p, shape, wrap(outside)) {
                Ok(()) => problems.push(format!(
                    "`{}` = {outside}: accepted, outside the schema's bound {b}",
                    name(p)
                )),
                Err(e) if !e.contains(&key_named) => problems.push(format!(
                    "`{}` = {outside}: refused, but the error does not name the key: {e}",
                    name(p)
                )),
                Err(_) => {}
            }
            // An inclusive bound is a value the key takes (whatever else it breaks); next to an
            // exclusive one other rules of the key may still refuse (`duration_s` of 1 ns).
            if inclusive
                && let Err(e) = check(p, shape, wrap(b))
                && e.contains(&key_named)
            {
                problems.push(format!(
                    "`{}` = {b}: the schema's bound itself, refused: {e}",
                    name(p)
                ));
            }
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} bounds tried");
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}
