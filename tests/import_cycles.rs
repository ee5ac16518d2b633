//! No two files of a crate import each other, directly or around a circle: within every crate
//! of the workspace, the graph of `crate::module` paths between its files (one module a file,
//! comments and unit-test modules left out, the crate root and `bin/` left out) has no cycle.
//! A circle among files is where one concept has been split in two; the emulator's loops and
//! its start were one (docs/architecture.md).

#![allow(clippy::unwrap_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file below `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file below `src` (`live/proxy.rs` -> `live::proxy`), or `None` for the
/// crate root and the binaries.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?.with_extension("");
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    match parts.first().map(String::as_str) {
        Some("bin") | Some("lib") | Some("main") => return None,
        _ => {}
    }
    let parts: Vec<&str> = parts
        .iter()
        .map(String::as_str)
        .filter(|p| *p != "mod")
        .collect();
    Some(parts.join("::"))
}

/// The code of a file without its comments and its `#[cfg(test)] mod tests`.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules of `names` that `code` (of module `from`) names by `crate::a::b...` paths: the
/// longest prefix that is a module of the crate, not `from` itself nor one of its parents.
fn imports(code: &str, from: &str, names: &BTreeSet<String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        let path: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        let parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
        for k in (1..=parts.len()).rev() {
            let m = parts[..k].join("::");
            if names.contains(&m) {
                if m != from && !from.starts_with(&format!("{m}::")) {
                    out.insert(m);
                }
                break;
            }
        }
    }
    out
}

/// The cycles of `graph` (its strongly connected components of more than one module).
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Two modules are in one component when each reaches the other.
    let reach = |from: &String| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(m) = todo.pop() {
            for n in &graph[&m] {
                if seen.insert(n.clone()) {
                    todo.push(n.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        graph.keys().map(|m| (m, reach(m))).collect();
    let mut done = BTreeSet::new();
    let mut out = vec![];
    for m in graph.keys() {
        if done.contains(m) || !reached[m].contains(m) {
            continue;
        }
        let comp: Vec<String> = graph
            .keys()
            .filter(|n| reached[m].contains(*n) && reached[*n].contains(m))
            .cloned()
            .collect();
        done.extend(comp.iter().cloned());
        out.push(comp);
    }
    out
}

/// The file-level import graph of the crate at `dir`.
fn graph_of(dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let src = dir.join("src");
    let mut files = vec![];
    rust_files(&src, &mut files);
    let modules: BTreeMap<String, String> = files
        .iter()
        .filter_map(|f| Some((module_of(&src, f)?, std::fs::read_to_string(f).unwrap())))
        .collect();
    let names: BTreeSet<String> = modules.keys().cloned().collect();
    modules
        .iter()
        .map(|(m, text)| (m.clone(), imports(&code_of(text), m, &names)))
        .collect()
}

#[test]
fn no_crate_has_a_circle_of_imports_between_its_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut crates = 0;
    let mut found = vec![];
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.join("Cargo.toml").is_file() || !dir.join("src").is_dir() {
            continue;
        }
        crates += 1;
        for c in cycles(&graph_of(&dir)) {
            found.push(format!(
                "{}: {}",
                dir.file_name().unwrap().to_string_lossy(),
                c.join(" <-> ")
            ));
        }
    }
    assert!(
        crates >= 20,
        "found only {crates} crates below {}",
        root.display()
    );
    assert!(
        found.is_empty(),
        "import circles between files:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_check_sees_a_circle() {
    let names: BTreeSet<String> = ["a", "b", "c", "d::e"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let code = |s: &str| code_of(s);
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", imports(&code("use crate::b::X;"), "a", &names)),
        ("b", imports(&code("fn f() { crate::c::g() }"), "b", &names)),
        // A path in a comment is no import: `crate::a`.
        (
            "c",
            imports(&code("// crate::a::x\nuse crate::d::e::Y;"), "c", &names),
        ),
        ("d::e", imports(&code("use crate::a::Z;"), "d::e", &names)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    assert_eq!(cycles(&graph), vec![vec!["a", "b", "c", "d::e"]]);
    let mut acyclic = graph.clone();
    acyclic.insert("d::e".into(), BTreeSet::new());
    assert!(cycles(&acyclic).is_empty());
    // A unit-test module's imports do not count.
    let t = "use crate::b::X;\n#[cfg(test)]\nmod tests {\n    use crate::c::Y;\n}\n";
    assert_eq!(
        imports(&code_of(t), "a", &names),
        BTreeSet::from(["b".to_string()])
    );
}
