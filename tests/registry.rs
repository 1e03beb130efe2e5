//! The registry is the only list of workbenches: the README's workbench table, the TUI's
//! tabs and the scenario keywords follow from it, and the app core names none of them.

use std::path::PathBuf;

use mxer::catalogue::WorkbenchId;
use mxer::tui::keys::KeyMap;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn readme_workbench_table_is_the_registry() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let head = "| scenario keyword | workbench | report section | what it does |";
    let start = readme.find(head).expect("README has the workbench table");
    let rows: Vec<&str> = readme[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    let expected: Vec<String> = WorkbenchId::ALL
        .iter()
        .map(|w| {
            format!(
                "| `{}` | {} | {} | {} |",
                w.keyword(),
                w.title(),
                w.section(),
                w.summary()
            )
        })
        .collect();
    assert_eq!(rows, expected, "README workbench table vs registry");
}

#[test]
fn tabs_follow_the_registry_order() {
    let ids: Vec<WorkbenchId> = mxer::app::tabs().iter().map(|t| t.id()).collect();
    assert_eq!(ids, WorkbenchId::ALL.to_vec());
    let app = mxer::app::tui_app(&root().join("scenarios"), None);
    let app_ids: Vec<WorkbenchId> = app.tabs.iter().map(|s| s.tab.id()).collect();
    assert_eq!(app_ids, WorkbenchId::ALL.to_vec());
}

#[test]
fn tab_keys_do_not_shadow_global_keys_or_each_other() {
    let global = KeyMap::default();
    for tab in mxer::app::tabs() {
        let keys = tab.keys();
        for (i, k) in keys.iter().enumerate() {
            assert!(
                !global.binds(k.code),
                "{} tab: {} is a global key",
                tab.id().title(),
                k.label
            );
            assert!(
                keys[..i].iter().all(|o| o.code != k.code),
                "{} tab binds {} twice",
                tab.id().title(),
                k.label
            );
        }
        assert!(!tab.views().is_empty() && tab.views().len() <= 9);
    }
}

#[test]
fn every_shipped_scenario_names_a_registered_workbench() {
    for (path, loaded) in mxer::scenario::list_dir(&root().join("scenarios")).unwrap() {
        let s = loaded.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let text = std::fs::read_to_string(&path).unwrap();
        let first = text
            .lines()
            .map(|l| l.trim())
            .find(|l| !l.is_empty() && !l.starts_with("//"))
            .unwrap();
        assert!(
            first.starts_with(&format!("{}(", s.workbench().keyword())),
            "{}: {first}",
            path.display()
        );
    }
}

/// The app core (app.rs, mod.rs, draw.rs, keys.rs, tab.rs) names no workbench: no module,
/// type or keyword of a registered workbench appears in its code.
#[test]
fn the_tui_core_names_no_workbench() {
    let core = ["app.rs", "mod.rs", "draw.rs", "keys.rs", "tab.rs"];
    for file in core {
        let text = std::fs::read_to_string(root().join("src/tui").join(file)).unwrap();
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for w in WorkbenchId::ALL {
            let kw = w.keyword();
            let module = kw.to_lowercase();
            for needle in [
                format!("{kw}("),
                format!("{kw}Bench"),
                format!("{kw}Tab"),
                format!("::{kw}"),
                format!("crate::{module}"),
                format!("{module}_tab"),
            ] {
                if file == "mod.rs" && needle == format!("{module}_tab") {
                    continue; // `pub mod <bench>_tab;` declares the tab files
                }
                assert!(
                    !code.contains(&needle),
                    "src/tui/{file} names the {} workbench (`{needle}`)",
                    w.title()
                );
            }
        }
    }
}

#[test]
fn an_unreadable_scenario_folder_is_shown_not_dropped() {
    let dir = root().join("no-such-folder");
    let app = mxer::app::tui_app(&dir, None);
    assert!(
        app.status.starts_with("cannot read the scenario folder")
            && app.status.contains("no-such-folder"),
        "{}",
        app.status
    );
}
