//! The global key map: one table of bindings; the help overlay and the README's key table
//! are checked against it, so they cannot go stale. Tab-local keys are each tab's own
//! ([`super::tab::Tab::keys`]) and must not reuse a key bound here.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Everything a global key can ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Quit,
    Back,
    Help,
    NextView,
    PrevView,
    Up,
    Down,
    PageUp,
    PageDown,
    Top,
    Bottom,
    Activate,
    OpenPicker,
    Rerun,
    Cancel,
    ToggleRecord,
    NextTab,
    PrevTab,
    JumpView(usize),
}

impl Action {
    pub fn describe(self) -> &'static str {
        match self {
            Action::Quit => "quit",
            Action::Back => "close overlay / quit",
            Action::Help => "this help",
            Action::NextView => "next view",
            Action::PrevView => "previous view",
            Action::Up => "move up",
            Action::Down => "move down",
            Action::PageUp => "page up",
            Action::PageDown => "page down",
            Action::Top => "first row",
            Action::Bottom => "last row",
            Action::Activate => "run / open the selection",
            Action::OpenPicker => "open the scenario picker",
            Action::Rerun => "run again",
            Action::Cancel => "cancel the running job",
            Action::ToggleRecord => "record .rrd after each run",
            Action::NextTab => "next workbench tab",
            Action::PrevTab => "previous workbench tab",
            Action::JumpView(_) => "jump to view 1-9",
        }
    }
}

/// One binding: key, modifiers that must be held, action, and how help shows the key.
#[derive(Clone, Debug)]
pub struct Binding {
    pub code: KeyCode,
    pub mods: KeyModifiers,
    pub action: Action,
    pub label: &'static str,
}

#[derive(Clone, Debug)]
pub struct KeyMap {
    pub bindings: Vec<Binding>,
}

fn b(code: KeyCode, action: Action, label: &'static str) -> Binding {
    Binding {
        code,
        mods: KeyModifiers::NONE,
        action,
        label,
    }
}

impl Default for KeyMap {
    fn default() -> Self {
        use KeyCode::*;
        let mut v = vec![
            b(Char('q'), Action::Quit, "q"),
            b(Esc, Action::Back, "Esc"),
            b(Char('?'), Action::Help, "?"),
            b(Tab, Action::NextView, "Tab"),
            b(BackTab, Action::PrevView, "Shift-Tab"),
            b(Right, Action::NextView, "→"),
            b(Char('l'), Action::NextView, "l"),
            b(Left, Action::PrevView, "←"),
            b(Char('h'), Action::PrevView, "h"),
            b(Up, Action::Up, "↑"),
            b(Char('k'), Action::Up, "k"),
            b(Down, Action::Down, "↓"),
            b(Char('j'), Action::Down, "j"),
            b(PageUp, Action::PageUp, "PgUp"),
            b(PageDown, Action::PageDown, "PgDn"),
            b(Home, Action::Top, "Home"),
            b(Char('g'), Action::Top, "g"),
            b(End, Action::Bottom, "End"),
            b(Char('G'), Action::Bottom, "G"),
            b(Enter, Action::Activate, "Enter"),
            b(Char('o'), Action::OpenPicker, "o"),
            b(Char('r'), Action::Rerun, "r"),
            b(Char('x'), Action::Cancel, "x"),
            b(Char('R'), Action::ToggleRecord, "R"),
            b(Char(']'), Action::NextTab, "]"),
            b(Char('['), Action::PrevTab, "["),
        ];
        const DIGITS: [&str; 9] = ["1", "2", "3", "4", "5", "6", "7", "8", "9"];
        for (k, label) in DIGITS.iter().enumerate() {
            v.push(b(
                Char((b'1' + k as u8) as char),
                Action::JumpView(k),
                label,
            ));
        }
        KeyMap { bindings: v }
    }
}

impl KeyMap {
    /// The action bound to a key press, if any. Shift is ignored for characters (it is
    /// already in the character) and Ctrl-C always quits.
    pub fn action(&self, ev: &KeyEvent) -> Option<Action> {
        if ev.modifiers.contains(KeyModifiers::CONTROL) && ev.code == KeyCode::Char('c') {
            return Some(Action::Quit);
        }
        let mods = ev.modifiers - KeyModifiers::SHIFT;
        self.bindings
            .iter()
            .find(|bd| bd.code == ev.code && bd.mods == mods)
            .map(|bd| bd.action)
    }

    /// Whether any global binding uses `code` (tab keys must not).
    pub fn binds(&self, code: KeyCode) -> bool {
        self.bindings.iter().any(|b| b.code == code)
    }

    /// Help lines: all keys of an action together, in first-binding order.
    pub fn help_lines(&self) -> Vec<(String, &'static str)> {
        let mut out: Vec<(String, &'static str)> = Vec::new();
        let mut seen: Vec<Action> = Vec::new();
        for bd in &self.bindings {
            let key_action = match bd.action {
                Action::JumpView(_) => Action::JumpView(0),
                a => a,
            };
            if seen.contains(&key_action) {
                continue;
            }
            seen.push(key_action);
            let keys: Vec<&str> = self
                .bindings
                .iter()
                .filter(|o| match (o.action, key_action) {
                    (Action::JumpView(_), Action::JumpView(_)) => true,
                    (a, k) => a == k,
                })
                .map(|o| o.label)
                .collect();
            let keys = if matches!(key_action, Action::JumpView(_)) {
                "1-9".to_string()
            } else {
                keys.join(" ")
            };
            out.push((keys, key_action.describe()));
        }
        out.push(("Ctrl-C".into(), "quit"));
        out
    }
}

/// Help lines of a tab's own keys: all keys of an id together, in first-binding order.
pub fn tab_help_lines(keys: &[super::tab::TabKey]) -> Vec<(String, &'static str)> {
    let mut out: Vec<(String, &'static str)> = Vec::new();
    let mut seen: Vec<u16> = Vec::new();
    for k in keys {
        if seen.contains(&k.id) {
            continue;
        }
        seen.push(k.id);
        let labels: Vec<&str> = keys
            .iter()
            .filter(|o| o.id == k.id)
            .map(|o| o.label)
            .collect();
        out.push((labels.join(" "), k.describe));
    }
    out
}
