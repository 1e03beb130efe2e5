//! The house's layering, checked on the source text: dependencies point one way (app →
//! adapters → catalogue → engines → shared core), engines build on one another only where
//! the list below allows it, and a workbench is named only in its own files, the catalogue
//! and the app module (README "Adding a workbench" says exactly that).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, with its text.
fn sources(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                out.push((p, text));
            }
        }
    }
    out.sort();
    out
}

/// The code of a file without comments (line comments and doc comments), so prose may name
/// anything.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            // keep `//` inside strings such as URLs: only strip when it starts the code
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level module a file belongs to (`src/tether/run.rs` → `tether`, `src/main.rs` →
/// `main`).
fn module_of(path: &Path) -> String {
    let rel = path.strip_prefix(root().join("src")).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// The crate modules a file's code refers to (`crate::x`, `super::` chains resolve to the
/// file's own module, so only `crate::` paths and `use crate::{..}` groups count).
fn referenced(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for pat in ["crate::", "mxer::"] {
        let mut rest = code;
        while let Some(i) = rest.find(pat) {
            let after = &rest[i + pat.len()..];
            if let Some(group) = after.strip_prefix('{') {
                // use crate::{a::b, c};
                let end = group.find('}').unwrap_or(group.len());
                for part in group[..end].split(',') {
                    let name: String = part
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        out.insert(name);
                    }
                }
            } else {
                let name: String = after
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
            rest = &rest[i + pat.len()..];
        }
    }
    out
}

const ENGINES: &[&str] = &["ahp", "tether", "capture", "quadtrap", "joint"];
const ADAPTERS: &[&str] = &["report", "record", "cli", "tui"];
const APP: &[&str] = &["app", "main"];
/// The engine-level list and the loader that parses into it: above the engines, below the
/// adapters.
const CATALOGUE: &[&str] = &["catalogue", "scenario"];
/// Engines that build on other engines (the list; the MXER cycle will add
/// `cycle → tether, capture`).
const ENGINE_DEPS: &[(&str, &str)] = &[("capture", "tether"), ("quadtrap", "capture")];

fn layer(m: &str) -> u8 {
    if APP.contains(&m) {
        4
    } else if ADAPTERS.contains(&m) {
        3
    } else if CATALOGUE.contains(&m) {
        2
    } else if ENGINES.contains(&m) {
        1
    } else {
        0
    }
}

#[test]
fn dependencies_point_one_way() {
    let mut bad = Vec::new();
    for (path, text) in sources(&root().join("src")) {
        let from = module_of(&path);
        for to in referenced(&code(&text)) {
            if to == from || to == "self" || to == "super" {
                continue;
            }
            let (lf, lt) = (layer(&from), layer(&to));
            let ok = if lf == 1 && lt == 1 {
                ENGINE_DEPS.contains(&(from.as_str(), to.as_str()))
            } else {
                // within a layer other than the engines' (adapters may use one another: a
                // recording embeds the table; the loader parses into the catalogue), or down
                lt <= lf
            };
            if !ok {
                bad.push(format!("{}: {from} → {to}", path.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "dependencies against the layering:\n{}",
        bad.join("\n")
    );
}

/// The files that belong to workbench `m`: its engine tree and its four adapter files.
fn own_files(m: &str) -> Vec<PathBuf> {
    let src = root().join("src");
    vec![
        src.join(m),
        src.join("report").join(format!("{m}.rs")),
        src.join("record").join(format!("{m}.rs")),
        src.join("cli").join(format!("{m}.rs")),
        src.join("tui").join(format!("{m}_tab.rs")),
    ]
}

#[test]
fn a_workbench_is_named_only_in_its_files_the_catalogue_and_the_app() {
    let src = root().join("src");
    let mut bad = Vec::new();
    for (path, text) in sources(&src) {
        let c = code(&text);
        let refs = referenced(&c);
        for &m in ENGINES {
            let mine = own_files(m).iter().any(|f| path.starts_with(f));
            let shared = [src.join("catalogue.rs"), src.join("app")]
                .iter()
                .any(|f| path.starts_with(f));
            // an engine that builds on `m` (and that engine's own adapter files) may name it
            let dependant = ENGINE_DEPS
                .iter()
                .filter(|(_, to)| *to == m)
                .any(|(by, _)| own_files(by).iter().any(|f| path.starts_with(f)));
            if mine || shared || dependant {
                continue;
            }
            // (`mod m;` lines in an adapter folder's mod.rs are not `crate::m` paths)
            if refs.contains(m) {
                bad.push(format!("{} names the `{m}` workbench", path.display()));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn readme_adding_a_workbench_names_the_files_the_tests_check() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme
        .find("## Adding a workbench")
        .expect("README has an \"Adding a workbench\" section");
    let section = &readme[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |i| i + 3);
    let section = &section[..end];
    for needle in [
        "src/catalogue.rs",
        "src/app/mod.rs",
        "src/report/",
        "src/record/",
        "src/cli/",
        "src/tui/",
        "tests/layers.rs",
    ] {
        assert!(
            section.contains(needle),
            "README \"Adding a workbench\" does not mention {needle}"
        );
    }
}

/// A README section's text, from its heading to the next `## `.
fn readme_section(heading: &str) -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme
        .find(heading)
        .unwrap_or_else(|| panic!("README has a \"{heading}\" section"));
    let section = &readme[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |i| i + 3);
    section[..end].to_string()
}

/// Every `code` span of the section names something that exists: a path (with a `/`) is a
/// file or folder of the repository (`<bench>` placeholders aside), and the first
/// identifier of any other span occurs in the sources as a word.
fn code_spans_exist(heading: &str) {
    let section = readme_section(heading);
    let mut corpus = String::new();
    for dir in ["src", "tests"] {
        for (_, text) in sources(&root().join(dir)) {
            corpus.push_str(&text);
            corpus.push('\n');
        }
    }
    let is_word = |w: &str| {
        corpus.match_indices(w).any(|(i, _)| {
            let before = corpus[..i].chars().next_back();
            let after = corpus[i + w.len()..].chars().next();
            let edge = |c: Option<char>| c.is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            edge(before) && edge(after)
        })
    };
    let mut missing = Vec::new();
    for (k, span) in section.split('`').enumerate() {
        if k % 2 == 0 || span.is_empty() || span.contains('<') {
            continue;
        }
        if span.contains('/') && !span.contains(' ') {
            if !root().join(span.trim_end_matches('/')).exists() {
                missing.push(span.to_string());
            }
            continue;
        }
        let ident: String = span
            .trim_start_matches("impl ")
            .trim_start_matches("pub ")
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        let last = ident.rsplit("::").next().unwrap_or("");
        if last.len() > 1
            && last.chars().next().is_some_and(|c| c.is_alphabetic())
            && !is_word(last)
        {
            missing.push(span.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "README \"{heading}\" names what the code does not have: {missing:?}"
    );
}

#[test]
fn readme_adding_a_workbench_names_what_exists() {
    code_spans_exist("## Adding a workbench");
}

#[test]
fn readme_adding_a_force_names_what_exists() {
    code_spans_exist("## Adding a force");
    let section = readme_section("## Adding a force");
    for needle in [
        "src/tether/force.rs",
        "tests/tether_forces.rs",
        "ForceModel",
    ] {
        assert!(
            section.contains(needle),
            "README \"Adding a force\" lacks {needle}"
        );
    }
}
