//! README.md and docs/*.md against behaviour: every `launcher` command in their shell blocks
//! runs (shortened with `--duration`, into a temporary `--out`) and writes the files README says
//! it writes; every flag of README's `launcher run` usage line is in `launcher run --help`;
//! every docs page is linked from README, and every relative link (file and heading) resolves.
#![allow(clippy::unwrap_used)]

mod support;
use std::path::Path;
use support::*;

fn readme() -> String {
    std::fs::read_to_string(repo().join("README.md")).unwrap()
}

/// The docs pages (`docs/*.md`), by path relative to the repository, sorted.
fn docs_pages() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(repo().join("docs"))
        .unwrap()
        .filter_map(|e| {
            let n = e.ok()?.file_name().to_string_lossy().into_owned();
            n.ends_with(".md").then(|| format!("docs/{n}"))
        })
        .collect();
    v.sort();
    v
}

/// README and every docs page, as (path, text).
fn all_pages() -> Vec<(String, String)> {
    let mut v = vec![("README.md".to_string(), readme())];
    for p in docs_pages() {
        let t = std::fs::read_to_string(repo().join(&p)).unwrap();
        v.push((p, t));
    }
    v
}

/// The `launcher` commands of README's ```sh blocks, as argument lists.
fn commands(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in text.lines() {
        if line.starts_with("```") {
            in_sh = line.trim() == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        for marker in [
            "./target/release/launcher ",
            "cargo run --release -p launcher -- ",
        ] {
            if let Some(i) = line.find(marker) {
                out.push(
                    line[i + marker.len()..]
                        .split_whitespace()
                        .map(str::to_string)
                        .collect(),
                );
            }
        }
    }
    out
}

/// The files README's quick start says a run writes: the `{a, b, ...}` list after `out/`.
fn run_files(text: &str) -> Vec<String> {
    let i = text
        .find("out/paper_passivity-<UTC time>/{")
        .expect("quick start file list");
    let rest = &text[i..];
    let (a, b) = (rest.find('{').unwrap(), rest.find('}').unwrap());
    rest[a + 1..b]
        .split(',')
        .map(|f| f.trim().to_string())
        .collect()
}

/// Replaces or adds `--flag value`.
fn set(args: &mut Vec<String>, flag: &str, value: &str) {
    if let Some(k) = args.iter().position(|a| a == flag) {
        args[k + 1] = value.to_string();
    } else {
        args.extend([flag.to_string(), value.to_string()]);
    }
}

#[test]
fn every_readme_command_runs_and_writes_the_files_readme_names() {
    let text = readme();
    // README's commands, then the docs pages' that README does not show already.
    let mut cmds = commands(&text);
    for (_, page) in all_pages().into_iter().skip(1) {
        for c in commands(&page) {
            if !cmds.contains(&c) {
                cmds.push(c);
            }
        }
    }
    let files = run_files(&text);
    assert_eq!(files.len(), 6, "{files:?}");
    let sweep_files = ["sweep.json", "sweep_pc_off.png", "sweep_pc_on.png"];
    for f in sweep_files {
        assert!(text.contains(&format!("`{f}`")), "README does not name {f}");
    }
    assert!(cmds.len() >= 6, "{cmds:?}");
    let base = temp_dir("readme");
    // One after the other: the real-time runs must not measure each other.
    for (i, cmd) in cmds.iter().enumerate() {
        let mut args = cmd.clone();
        let out = base.join(format!("c{i}"));
        set(&mut args, "--out", &out.to_string_lossy());
        let expect: Vec<String> = match args[0].as_str() {
            "sweep" => {
                set(&mut args, "--duration", "0.5");
                set(&mut args, "--x-steps", "2");
                set(&mut args, "--y-steps", "1");
                sweep_files.iter().map(|f| f.to_string()).collect()
            }
            "run" | "sim" => {
                set(&mut args, "--duration", "1");
                // A live view on a free port: README's default 8765 may be another run's.
                if let Some(k) = args.iter().position(|a| a == "--live") {
                    match args.get(k + 1) {
                        Some(v) if !v.starts_with("--") => args[k + 1] = "127.0.0.1:0".into(),
                        _ => args.insert(k + 1, "127.0.0.1:0".into()),
                    }
                }
                if args[0] == "run" {
                    set(&mut args, "--prefix", &prefix(&format!("rd{i}")));
                }
                files.clone()
            }
            other => panic!("README command `{other}` not covered"),
        };
        let o = launcher().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let what = cmd.join(" ");
        if args.iter().any(|a| a == "--live") && !cfg!(feature = "live") {
            // This test's launcher is built without the live view: README's `--live` commands
            // are refused at once, naming the flag and the build that has it.
            assert_eq!(o.status.code(), Some(2), "{what}: {err}");
            assert!(
                err.contains("--live") && err.contains("--features launcher/live"),
                "{err}"
            );
            eprintln!("{what}: refused without the live feature, as it should be");
            continue;
        }
        if o.status.code() == Some(1) {
            // A real-time run on a loaded host may latch a stale input (README, "Watchdogs"):
            // a failed run, said so, with its files written. Anything else is a fault.
            let s = summary(&out);
            assert_eq!(s["failure"]["reason"], "stale", "{what}: {err}");
            eprintln!("{what}: failed on a host stall (stale input), files checked");
        } else {
            assert!(o.status.success(), "{what}: {err}");
        }
        for f in &expect {
            assert!(Path::new(&out).join(f).is_file(), "{what}: no {f}");
        }
        if args[0] != "sweep" {
            let s = summary(&out);
            assert!(s["invocation"]["command_line"].as_str().is_some(), "{what}");
            assert!(
                err.contains(&*out.to_string_lossy()),
                "{what}: does not say where: {err}"
            );
        }
        eprintln!("{what}: ok");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn every_flag_of_the_readme_usage_line_is_in_help() {
    let text = readme();
    let line = text
        .lines()
        .find(|l| l.starts_with("`launcher run SCENARIO"))
        .expect("usage line");
    let help = launcher().args(["run", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    let flags: Vec<&str> = line
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
        .filter(|w| w.starts_with("--"))
        .collect();
    assert!(flags.len() >= 8, "{flags:?}");
    for f in flags {
        assert!(
            help.contains(f),
            "{f} in README but not in `launcher run --help`"
        );
    }
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a page's headings (outside code blocks).
fn anchors(text: &str) -> Vec<String> {
    let mut fence = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            fence = !fence;
        } else if !fence && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// The targets of a page's markdown links `](target)` (inline code and code blocks left out).
fn links(text: &str) -> Vec<String> {
    let mut fence = false;
    let mut prose = String::new();
    for line in text.lines() {
        if line.starts_with("```") {
            fence = !fence;
        } else if !fence {
            // Inline code holds examples, not links.
            let mut in_code = false;
            for part in line.split('`') {
                if !in_code {
                    prose.push_str(part);
                }
                in_code = !in_code;
            }
            prose.push('\n');
        }
    }
    prose
        .match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &prose[i + 2..];
            rest.find(')').map(|j| rest[..j].trim().to_string())
        })
        .collect()
}

#[test]
fn every_docs_page_is_linked_from_readme_and_every_relative_link_resolves() {
    let text = readme();
    let readme_links = links(&text);
    for page in docs_pages() {
        assert!(
            readme_links
                .iter()
                .any(|l| l.split('#').next() == Some(page.as_str())),
            "{page} is not linked from README.md"
        );
    }
    let pages = all_pages();
    let mut checked = 0;
    let mut broken = Vec::new();
    for (path, page) in &pages {
        let dir = Path::new(path).parent().unwrap_or(Path::new(""));
        for l in links(page) {
            if l.contains("://") || l.starts_with("mailto:") {
                continue;
            }
            let (file, anchor) = l.split_once('#').unwrap_or((&l, ""));
            let target = if file.is_empty() {
                Path::new(path).to_path_buf()
            } else {
                dir.join(file)
            };
            checked += 1;
            let full = repo().join(&target);
            if !full.exists() {
                broken.push(format!("{path}: `{l}`: no {}", target.display()));
                continue;
            }
            if !anchor.is_empty() && target.extension().is_some_and(|e| e == "md") {
                let t = std::fs::read_to_string(&full).unwrap();
                if !anchors(&t).iter().any(|a| a == anchor) {
                    broken.push(format!("{path}: `{l}`: no heading #{anchor}"));
                }
            }
        }
    }
    assert!(checked >= 30, "only {checked} links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_link_reader_finds_links_and_anchors() {
    let t =
        "# A title: (x)-(y), `z`\n[a](b.md#c) `[no](link)`\n```\n[no](code)\n```\n![i\nj](img.png)";
    assert_eq!(links(t), ["b.md#c", "img.png"]);
    assert_eq!(anchors(t), ["a-title-x-y-z"]);
}
