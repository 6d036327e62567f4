//! Tidiness rules that a reviewer would otherwise check by hand (as rust-analyzer's `tidy` test does):
//! - docs, sources and tests describe the project as it is: no diary forms (work periods such as "session 14" or
//!   "since session 3", "this machine", tracker numbers such as "issue 26", clock stamps such as "14:06-14:10" or
//!   "13:05 UTC", calendar dates); history lives in git;
//! - no source line is wider than rustfmt's `max_width` (rustfmt does not break comments or long strings; rows
//!   of Markdown tables in doc comments are exempt);
//! - every library crate warns on missing docs, and every public item of a library crate has a doc comment.
//!
//! The diary patterns are the forms a work log uses, not the words alone: "a Jupyter session", "an HTTP
//! session" or "the machine's 2 s gyration" pass.

use aggpack_integration_tests::workspace_root;
use std::path::{Path, PathBuf};

/// The folders whose files are checked, relative to the workspace root.
const ROOTS: &[&str] = &["docs", "crates", "xtask", "tests"];

/// File endings of the text files checked for diary forms.
const TEXT_ENDINGS: &[&str] = &[".rs", ".md", ".toml", ".py", ".sh", ".in", ".txt"];

/// The library crates: their public items need doc comments.
const LIBRARY_CRATES: &[&str] = &[
    "units-and-materials",
    "numerics",
    "gradation",
    "mixdesign",
    "packing-analytic",
    "structure-zones",
    "voronoi-cvt",
    "shape-gen",
    "dem-core",
    "sgc-sim",
    "shape-study",
    "vtk-xml",
    "peer-io",
];

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn checked_files(endings: &[&str]) -> Vec<PathBuf> {
    let root = workspace_root();
    let mut out = Vec::new();
    for r in ROOTS {
        files_under(&root.join(r), &mut out);
    }
    out.retain(|p| {
        let name = p.to_string_lossy();
        endings.iter().any(|e| name.ends_with(e))
    });
    out
}

fn relative(p: &Path) -> String {
    let root = workspace_root();
    p.strip_prefix(&root).unwrap_or(p).display().to_string()
}

/// Whether `s` starts with an ASCII digit.
fn digit_first(s: &str) -> bool {
    s.chars().next().is_some_and(|c| c.is_ascii_digit())
}

/// Whether the word before byte `at` of `line` (lowercase) is one of `words`.
fn word_before(line: &str, at: usize, words: &[&str]) -> bool {
    let before = line[..at].trim_end();
    let word = before.rsplit(|c: char| !c.is_alphanumeric() && c != '-').next().unwrap_or("");
    words.contains(&word)
}

/// The diary form in `line`, if any (the line is lowercased first).
fn diary_form(line: &str) -> Option<&'static str> {
    let l = line.to_lowercase();
    for (at, _) in l.match_indices("session") {
        let after = &l[at + "session".len()..];
        let after = after.strip_prefix('s').unwrap_or(after);
        if let Some(rest) = after.strip_prefix(' ').or_else(|| after.strip_prefix('-')) {
            if digit_first(rest) {
                return Some("a numbered work period (\"session N\")");
            }
        }
        let words = ["this", "since", "first", "second", "third", "earlier", "previous", "last", "next", "that"];
        if word_before(&l, at, &words) {
            return Some("a work period (\"this/since/earlier session\")");
        }
    }
    if l.contains("this machine") {
        return Some("\"this machine\"");
    }
    for (at, _) in l.match_indices("issue") {
        let after = &l[at + "issue".len()..];
        let after = after.strip_prefix('s').unwrap_or(after);
        let after = after.strip_prefix(' ').unwrap_or(after);
        let after = after.strip_prefix('#').unwrap_or(after);
        if digit_first(after) {
            return Some("a tracker number (\"issue N\")");
        }
    }
    if clock_stamp(&l) {
        return Some("a clock stamp (\"14:06-14:10\", \"13:05 UTC\")");
    }
    if calendar_date(&l) {
        return Some("a calendar date (\"2026-12-23\")");
    }
    None
}

/// `h:mm` or `hh:mm` at byte `i` of `b` (not preceded by a digit or a colon): its length.
fn time_at(b: &[u8], i: usize) -> Option<usize> {
    if i > 0 && (b[i - 1].is_ascii_digit() || b[i - 1] == b':') {
        return None;
    }
    let d = |k: usize| b.get(k).is_some_and(|c| c.is_ascii_digit());
    let h = if d(i) && d(i + 1) {
        2
    } else if d(i) {
        1
    } else {
        return None;
    };
    if b.get(i + h) != Some(&b':') || !d(i + h + 1) || !d(i + h + 2) || d(i + h + 3) {
        return None;
    }
    Some(h + 3)
}

/// A range of clock times (`14:06-14:10`) or a time in UTC (`13:05 utc`).
fn clock_stamp(l: &str) -> bool {
    let b = l.as_bytes();
    (0..b.len()).any(|i| {
        time_at(b, i).is_some_and(|n| {
            let rest = &l[i + n..];
            rest.starts_with(" utc")
                || rest.strip_prefix('-').or_else(|| rest.strip_prefix(" - ")).is_some_and(|r| {
                    let j = l.len() - r.len();
                    time_at(b, j).is_some()
                })
        })
    })
}

/// A date `20yy-mm-dd`.
fn calendar_date(l: &str) -> bool {
    let b = l.as_bytes();
    let d = |k: usize| b.get(k).is_some_and(|c| c.is_ascii_digit());
    (0..b.len()).any(|i| {
        (i == 0 || !b[i - 1].is_ascii_digit())
            && b[i] == b'2'
            && b.get(i + 1) == Some(&b'0')
            && d(i + 2)
            && d(i + 3)
            && b.get(i + 4) == Some(&b'-')
            && d(i + 5)
            && d(i + 6)
            && b.get(i + 7) == Some(&b'-')
            && d(i + 8)
            && d(i + 9)
            && !d(i + 10)
    })
}

#[test]
fn diary_patterns_match_the_log_forms_only() {
    for log in [
        "docs/PERFORMANCE.md, session 13",
        "sessions 8-11",
        "the session-3 servo",
        "Since session 14 the scene",
        "not resolved in this session",
        "rerun in the second session",
        "costs 10-40 us on this machine",
        "(sgc-sim, issue 7)",
        "issues 3 and 4",
        "the lead at 14:38-14:58 UTC",
        "rerun 13:05 - 13:32",
        "one frozen build (13:05 UTC)",
        "Measured 2026-12-12",
    ] {
        assert!(diary_form(log).is_some(), "not caught: {log}");
    }
    for fine in [
        "a Jupyter session",
        "the HTTP session",
        "sessions of a web server",
        "the machine's 2 s gyration",
        "issue a warning",
        "the issue tracker",
        "sieve #8",
        "ratio 2:1:0.5",
        "at t = 1:30",
        "version 2.0.1",
        "12:00",
    ] {
        assert_eq!(diary_form(fine), None, "false positive: {fine}");
    }
}

#[test]
fn docs_and_sources_speak_of_the_project_as_it_is() {
    let me = Path::new(file!()).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let mut found = Vec::new();
    for p in checked_files(TEXT_ENDINGS) {
        if p.file_name().is_some_and(|n| n.to_string_lossy() == me) && relative(&p).starts_with("tests") {
            continue; // this file states the patterns
        }
        let Ok(text) = std::fs::read_to_string(&p) else { continue };
        for (k, line) in text.lines().enumerate() {
            if let Some(what) = diary_form(line) {
                found.push(format!("{}:{}: {what}: {}", relative(&p), k + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "{} lines speak of work periods, this machine, tracker numbers or clock times (history lives in git; \
         figures go in a doc section with the command, commit and CPU):\n{}",
        found.len(),
        found.join("\n")
    );
}

/// rustfmt's `max_width` from `rustfmt.toml` (100, rustfmt's default, without one).
fn max_width() -> usize {
    let text = std::fs::read_to_string(workspace_root().join("rustfmt.toml")).unwrap_or_default();
    text.lines()
        .filter_map(|l| l.split_once('='))
        .find(|(k, _)| k.trim() == "max_width")
        .and_then(|(_, v)| v.trim().parse().ok())
        .unwrap_or(100)
}

#[test]
fn no_source_line_is_wider_than_rustfmt_allows() {
    let width = max_width();
    let mut found = Vec::new();
    for p in checked_files(&[".rs"]) {
        let Ok(text) = std::fs::read_to_string(&p) else { continue };
        for (k, line) in text.lines().enumerate() {
            let n = line.chars().count();
            // A row of a Markdown table in a doc comment cannot be wrapped.
            let table_row = ["//! |", "/// |"].iter().any(|p| line.trim_start().starts_with(p));
            if n > width && !table_row {
                found.push(format!("{}:{}: {n} characters", relative(&p), k + 1));
            }
        }
    }
    assert!(found.is_empty(), "{} lines wider than {width} (rustfmt.toml):\n{}", found.len(), found.join("\n"));
}

/// A public item's keyword after `pub ` (fields are `name:`), or `None` if the line declares none.
fn public_item(line: &str) -> Option<&str> {
    let rest = line.trim_start().strip_prefix("pub ")?;
    let rest = rest.strip_prefix("unsafe ").unwrap_or(rest);
    let rest = rest.strip_prefix("const fn ").map(|_| "fn ").unwrap_or(rest);
    for kw in ["fn ", "struct ", "enum ", "trait ", "const ", "static ", "type ", "union ", "mod "] {
        if rest.starts_with(kw) {
            return Some(kw.trim());
        }
    }
    // A field of a public struct, or a public tuple field is not an item on its own line.
    let field = rest.split_once(':').map(|(name, _)| name);
    field.filter(|n| !n.is_empty() && n.chars().all(|c| c.is_alphanumeric() || c == '_')).map(|_| "field")
}

/// Whether the item declared at line `k` of `lines` has a doc comment: `///` lines or `#[doc]` above it,
/// skipping attributes and plain comments; for `pub mod name;`, an inner `//!` doc in the module's file counts.
fn documented(lines: &[&str], k: usize, file: &Path) -> bool {
    let mut j = k;
    while j > 0 {
        j -= 1;
        let l = lines[j].trim_start();
        if l.starts_with("///") || l.starts_with("#[doc") {
            return true;
        }
        // Attributes (possibly spanning lines: a line ending an attribute starts with `)` or `]`) and comments.
        if l.starts_with("#[") || l.starts_with("//") || l.starts_with(')') || l.starts_with(']') {
            continue;
        }
        if l.ends_with(',') && !l.ends_with("},") && !l.ends_with(";,") && lines[j].starts_with("        ") {
            // inside a multi-line attribute argument list
            continue;
        }
        break;
    }
    let line = lines[k].trim();
    if let Some(name) = line.strip_prefix("pub mod ").and_then(|r| r.strip_suffix(';')) {
        let dir = file.parent().unwrap_or(Path::new("."));
        let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let base = if matches!(stem, "lib" | "mod" | "main") { dir.to_path_buf() } else { dir.join(stem) };
        for candidate in [base.join(format!("{name}.rs")), base.join(name).join("mod.rs")] {
            if let Ok(text) = std::fs::read_to_string(candidate) {
                return text.trim_start().starts_with("//!");
            }
        }
    }
    false
}

/// Whether the field declared at line `k` belongs to a `pub` struct or enum (a `pub(crate)` type's fields are not
/// part of the crate's surface).
fn in_public_type(lines: &[&str], k: usize) -> bool {
    let indent = |l: &str| l.len() - l.trim_start().len();
    let own = indent(lines[k]);
    lines[..k]
        .iter()
        .rev()
        .find(|l| !l.trim().is_empty() && indent(l) < own)
        .is_some_and(|l| l.trim_start().starts_with("pub struct ") || l.trim_start().starts_with("pub enum "))
}

/// The line ranges of `#[cfg(test)]` modules (whose `pub` items are not part of the crate's surface).
fn test_module_lines(lines: &[&str]) -> Vec<bool> {
    let mut in_test = vec![false; lines.len()];
    let mut k = 0;
    while k < lines.len() {
        if lines[k].trim() == "#[cfg(test)]" && lines.get(k + 1).is_some_and(|l| l.trim_start().starts_with("mod ")) {
            let indent = lines[k].len() - lines[k].trim_start().len();
            let close = format!("{}}}", " ".repeat(indent));
            let mut e = k + 1;
            while e < lines.len() && lines[e] != close {
                e += 1;
            }
            for flag in in_test.iter_mut().take(e.min(lines.len() - 1) + 1).skip(k) {
                *flag = true;
            }
            k = e;
        }
        k += 1;
    }
    in_test
}

#[test]
fn every_library_crate_documents_its_public_items() {
    let root = workspace_root();
    let mut found = Vec::new();
    for c in LIBRARY_CRATES {
        let src = root.join("crates").join(c).join("src");
        let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap_or_default();
        if !(lib.contains("#![warn(missing_docs)]") || lib.contains("#![deny(missing_docs)]")) {
            found.push(format!("crates/{c}/src/lib.rs: no #![warn(missing_docs)]"));
        }
        let mut files = Vec::new();
        files_under(&src, &mut files);
        for p in files.iter().filter(|p| p.extension().is_some_and(|e| e == "rs")) {
            let Ok(text) = std::fs::read_to_string(p) else { continue };
            let lines: Vec<&str> = text.lines().collect();
            let in_test = test_module_lines(&lines);
            for (k, line) in lines.iter().enumerate() {
                if in_test[k] {
                    continue;
                }
                if let Some(kind) = public_item(line) {
                    if kind == "field" && !in_public_type(&lines, k) {
                        continue;
                    }
                    if !documented(&lines, k, p) {
                        found.push(format!("{}:{}: public {kind} without a doc comment", relative(p), k + 1));
                    }
                }
            }
        }
    }
    assert!(found.is_empty(), "{} public items without docs:\n{}", found.len(), found.join("\n"));
}
