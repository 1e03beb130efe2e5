//! The scenario loader never panics: the fuzz corpus replayed (stable, in CI), every
//! shipped scenario serialised and parsed back to the same value, and seeded random
//! mutations of the shipped files. (The hour-long libFuzzer run is in `fuzz/`; README.)

use std::path::{Path, PathBuf};

use mxer::rng::Rng;
use mxer::scenario::{self, Scenario};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.is_file());
    v.sort();
    v
}

/// Parse `text` and demand an outcome (a scenario, or an error with a message), not a panic.
fn load_must_not_panic(text: &str, what: &str) {
    let r = std::panic::catch_unwind(|| match scenario::parse(text, "input.ron") {
        Ok(s) => {
            let _ = (s.name().len(), s.description().len());
        }
        Err(e) => {
            assert!(!e.to_string().is_empty() && !e.summary().is_empty());
        }
    });
    if r.is_err() {
        let dump = std::env::temp_dir().join("mxer-panicking-input.ron");
        let _ = std::fs::write(&dump, text);
        panic!(
            "the loader panicked on {what}; input written to {}",
            dump.display()
        );
    }
}

#[test]
fn the_fuzz_corpus_replays_without_panics() {
    let corpus = files(&root().join("fuzz/corpus/scenario"));
    assert!(corpus.len() >= 20, "the corpus is in fuzz/corpus/scenario");
    for f in &corpus {
        let bytes = std::fs::read(f).unwrap();
        if let Ok(text) = std::str::from_utf8(&bytes) {
            load_must_not_panic(text, &f.display().to_string());
        }
    }
}

fn ron_options() -> ron::Options {
    use ron::extensions::Extensions;
    ron::Options::default()
        .with_default_extension(Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_default_extension(Extensions::IMPLICIT_SOME)
}

#[test]
fn every_shipped_scenario_round_trips() {
    let shipped = scenario::list_dir(&root().join("scenarios")).unwrap();
    assert!(!shipped.is_empty());
    for (path, loaded) in shipped {
        let s: Scenario = loaded.unwrap_or_else(|e| panic!("{e}"));
        let text = ron_options()
            .to_string_pretty(&s, ron::ser::PrettyConfig::default())
            .unwrap_or_else(|e| panic!("{}: cannot serialise: {e}", path.display()));
        let back = scenario::parse(&text, "round-trip.ron").unwrap_or_else(|e| {
            panic!(
                "{}: the serialised form does not load: {e}\n{text}",
                path.display()
            )
        });
        assert!(
            back == s,
            "{}: round trip changed the scenario",
            path.display()
        );
    }
}

/// One random edit of `text`: a byte flipped, a span deleted or duplicated, a token
/// inserted (numbers, brackets, names the schema knows), or the text cut short.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut b = text.as_bytes().to_vec();
    let n = b.len().max(1);
    let at = rng.below(n as u64) as usize;
    const TOKENS: [&str; 16] = [
        "(",
        ")",
        "[",
        "]",
        ",",
        ":",
        "-1e309",
        "NaN",
        "inf",
        "0",
        "-0.0",
        "1e-320",
        "Some(",
        "None",
        "\"",
        "18446744073709551616",
    ];
    match rng.below(6) {
        0 => {
            if let Some(c) = b.get_mut(at) {
                *c ^= 1 << rng.below(7);
            }
        }
        1 => {
            let len = (rng.below(64) as usize).min(b.len() - at.min(b.len()));
            b.drain(at..at + len);
        }
        2 => {
            let len = (rng.below(64) as usize).min(b.len() - at.min(b.len()));
            let span = b[at..at + len].to_vec();
            b.splice(at..at, span);
        }
        3 => {
            let t = TOKENS[rng.below(TOKENS.len() as u64) as usize];
            b.splice(at..at, t.bytes());
        }
        4 => b.truncate(at),
        _ => {
            // Replace a number with an extreme one.
            let t = ["1e308", "-1e308", "0", "4294967296", "1e-300"][rng.below(5) as usize];
            if let Some(p) = b[at..].iter().position(|c| c.is_ascii_digit()) {
                let s = at + p;
                let e = b[s..]
                    .iter()
                    .position(|c| !(c.is_ascii_digit() || *c == b'.' || *c == b'e'))
                    .map_or(b.len(), |q| s + q);
                b.splice(s..e, t.bytes());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
fn random_mutations_of_the_shipped_files_never_panic() {
    let mut rng = Rng::seed(2007);
    let mut texts: Vec<(String, String)> = files(&root().join("scenarios"))
        .into_iter()
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    texts.extend(
        files(&root().join("tests/bad"))
            .into_iter()
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .map(|p| {
                (
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            }),
    );
    let mut refused = 0usize;
    let rounds = 400;
    for (name, text) in &texts {
        let mut t = text.clone();
        for k in 0..rounds {
            // Chains of up to 3 edits, restarting from the file every 10 rounds.
            if k % 10 == 0 {
                t = text.clone();
            }
            for _ in 0..=rng.below(3) {
                t = mutate(&t, &mut rng);
            }
            load_must_not_panic(&t, &format!("mutation {k} of {name}"));
            refused += scenario::parse(&t, "m.ron").is_err() as usize;
        }
    }
    // Most mutations must be refused (a test that every input is accepted would pass too).
    assert!(refused > texts.len() * rounds / 2, "{refused}");
}
