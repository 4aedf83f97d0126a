//! Every command the documentation shows is run, so the docs cannot drift from the program.
//!
//! README.md and every page of docs/guide/ are read as a user reads them: in a fenced block, a
//! line `$ stratotether …` (continued by a trailing `\`) is a command, and the lines after it up
//! to the next `$ ` line or the end of the block are its output. Each page's commands run in
//! order, as the user would type them, in one scratch folder that links the repository's
//! `scenarios/`, `tests/` and `tools/`, so that relative paths read the bundled data and outputs
//! land in the scratch folder. The conventions, which the pages state where they use them:
//!
//! - The shown output is compared with stdout line by line (trailing spaces ignored). A line
//!   `…` alone stands for lines left out: the pieces between such lines must appear whole and in
//!   order, the first at the start unless the block opens with `…`, the last at the end unless it
//!   closes with `…`. No output shown: nothing compared.
//! - A command ends with exit status 0 unless its line says `# exit status N`.
//! - A command whose line says `# needs …` (a download, a network, a file the user makes) is not
//!   run; it is listed in the test's output with its reason, never skipped silently.
//!
//! Commands that are not `stratotether` (`cargo`, `python3`) are shown with `$ ` too, and end the
//! output of the command before them, but are not run here: they have tests of their own.

use crate::cli::scratch;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One command found in a page.
#[derive(Debug)]
struct DocCommand {
    /// The page and line, for messages.
    place: String,
    /// The arguments after `stratotether`, split as a shell would (quotes, backslashes).
    args: Vec<String>,
    /// The exit status the page states (`# exit status N`), else 0.
    status: i32,
    /// Why it is not run (`# needs …`), if so.
    needs: Option<String>,
    /// The output lines shown under it (empty: not shown).
    shown: Vec<String>,
}

/// The `$ stratotether` commands of a Markdown page, in order.
fn commands_of(page: &Path) -> Vec<DocCommand> {
    let text = std::fs::read_to_string(page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
    let name = page.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    let mut commands = Vec::new();
    let mut fence: Option<&str> = None;
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let trimmed = line.trim_start();
        if let Some(open) = fence {
            if trimmed.starts_with(open) && trimmed.trim_start_matches('`').trim().is_empty() {
                fence = None;
                i += 1;
                continue;
            }
            if let Some(rest) = trimmed.strip_prefix("$ stratotether") {
                let place = format!("{name}:{}", i + 1);
                let mut command_line = rest.to_string();
                while command_line.ends_with('\\') && i + 1 < lines.len() {
                    command_line.pop();
                    i += 1;
                    command_line.push(' ');
                    command_line.push_str(lines[i].trim());
                }
                let (words, comment) = shell_words(&command_line, &place);
                let status = comment
                    .as_deref()
                    .and_then(|c| c.strip_prefix("exit status "))
                    .map(|n| {
                        let digits: String = n.chars().take_while(char::is_ascii_digit).collect();
                        digits.parse().unwrap_or_else(|_| panic!("{place}: `# exit status {n}` names no status"))
                    })
                    .unwrap_or(0);
                let needs = comment.filter(|c| c.starts_with("needs "));
                let mut shown = Vec::new();
                while i + 1 < lines.len() {
                    let next = lines[i + 1];
                    let next_trimmed = next.trim_start();
                    if next_trimmed.starts_with("$ ") || next_trimmed.starts_with(fence.unwrap_or("```")) {
                        break;
                    }
                    shown.push(next.trim_end().to_string());
                    i += 1;
                }
                while shown.last().is_some_and(|l| l.is_empty()) {
                    shown.pop();
                }
                commands.push(DocCommand { place, args: words, status, needs, shown });
            }
        } else if trimmed.starts_with("```") {
            let ticks = trimmed.len() - trimmed.trim_start_matches('`').len();
            fence = Some(&trimmed[..ticks]);
        }
        i += 1;
    }
    commands
}

/// A command line split into words as a POSIX shell would (single and double quotes,
/// backslashes), and the comment after an unquoted `#` that begins a word.
fn shell_words(line: &str, place: &str) -> (Vec<String>, Option<String>) {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '#' if !in_word => {
                let comment: String = chars.collect();
                return (words, Some(comment.trim().to_string()));
            }
            ' ' | '\t' => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            '\'' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(q) => word.push(q),
                        None => panic!("{place}: unclosed ' in the command"),
                    }
                }
            }
            '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => word.extend(chars.next()),
                        Some(q) => word.push(q),
                        None => panic!("{place}: unclosed \" in the command"),
                    }
                }
            }
            '\\' => {
                in_word = true;
                word.extend(chars.next());
            }
            '|' | '>' | '<' | ';' | '&' | '*' | '?' => {
                panic!("{place}: `{c}` in a documented command: the docs test runs no shell; write the command plainly")
            }
            _ => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        words.push(word);
    }
    (words, None)
}

/// Whether `actual` shows what the page shows: equal line by line, or, where the page has `…`
/// lines, every shown piece whole and in order (anchored at the ends the page does not open).
fn matches_shown(shown: &[String], actual: &[String]) -> Result<(), String> {
    let is_gap = |l: &String| matches!(l.trim(), "…" | "...");
    let open_start = shown.first().is_some_and(is_gap);
    let open_end = shown.last().is_some_and(is_gap);
    let pieces: Vec<&[String]> = shown.split(|l| is_gap(l)).filter(|p| !p.is_empty()).collect();
    if pieces.len() == 1 && !open_start && !open_end {
        return if pieces[0] == actual { Ok(()) } else { Err(first_difference(pieces[0], actual)) };
    }
    let mut at = 0;
    for (k, piece) in pieces.iter().enumerate() {
        let found = if k == 0 && !open_start {
            actual.starts_with(piece).then_some(0)
        } else if k == pieces.len() - 1 && !open_end {
            (actual.len() >= at + piece.len() && actual.ends_with(piece)).then(|| actual.len() - piece.len())
        } else {
            (at..=actual.len().saturating_sub(piece.len())).find(|&s| actual[s..].starts_with(piece))
        };
        match found {
            Some(start) if start >= at => at = start + piece.len(),
            _ => {
                let best = (0..actual.len()).find(|&s| actual[s] == piece[0]).unwrap_or(at.min(actual.len()));
                let end = (best + piece.len()).min(actual.len());
                return Err(format!(
                    "the shown piece {} of {} is not in the output in order; it starts\n  {}\nnearest output:\n{}",
                    k + 1,
                    pieces.len(),
                    piece[0],
                    first_difference(piece, &actual[best..end])
                ));
            }
        }
    }
    Ok(())
}

/// The first line where two outputs differ, for a failure message.
fn first_difference(shown: &[String], actual: &[String]) -> String {
    let k = shown.iter().zip(actual).position(|(a, b)| a != b).unwrap_or(shown.len().min(actual.len()));
    format!(
        "line {}: the page shows\n  {:?}\nthe program prints\n  {:?}\n({} lines shown, {} printed)",
        k + 1,
        shown.get(k).map(String::as_str).unwrap_or("<end>"),
        actual.get(k).map(String::as_str).unwrap_or("<end>"),
        shown.len(),
        actual.len()
    )
}

/// Runs every command of one page (a path from the repository root) and fails with every
/// difference found.
fn run_page(relative: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = root.join(relative);
    if !page.exists() {
        // A page another branch adds (the Python package's) is listed before it arrives.
        println!("{relative}: not in this tree, nothing to run");
        return;
    }
    let commands = commands_of(&page);
    let dir = scratch(&format!("docs-{}", relative.replace(['/', '.'], "-")));
    for linked in ["scenarios", "tests", "tools"] {
        std::os::unix::fs::symlink(root.join(linked), dir.join(linked)).unwrap();
    }
    let mut failures = Vec::new();
    for command in &commands {
        if let Some(reason) = &command.needs {
            println!("{}: not run ({reason}): stratotether {}", command.place, command.args.join(" "));
            continue;
        }
        let out = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(&command.args)
            .current_dir(&dir)
            .output()
            .expect("the binary runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let actual: Vec<String> = stdout.lines().map(|l| l.trim_end().to_string()).collect();
        let mut problems = Vec::new();
        if out.status.code() != Some(command.status) {
            problems.push(format!(
                "exit status {:?}, the page expects {}; stderr:\n{}",
                out.status.code(),
                command.status,
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        if !command.shown.is_empty() {
            if let Err(why) = matches_shown(&command.shown, &actual) {
                problems.push(why);
            }
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: stratotether {}\n{}",
                command.place,
                command.args.join(" "),
                problems.join("\n")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} commands differ from the page:\n\n{}",
        failures.len(),
        commands.len(),
        failures.join("\n\n")
    );
}

/// The pages whose commands are run: README.md and every page of docs/guide/.
const PAGES: &[&str] = &[
    "README.md",
    "docs/guide/README.md",
    "docs/guide/replay.md",
    "docs/guide/foxglove.md",
    "docs/guide/launch.md",
    "docs/guide/dynamics.md",
    "docs/guide/design.md",
    "docs/guide/gas.md",
    "docs/guide/wind-data.md",
    "docs/guide/report.md",
    "docs/guide/library.md",
    "docs/guide/plans.md",
    "docs/guide/climatology.md",
    "docs/guide/limits.md",
    "docs/guide/safety.md",
    "docs/guide/verification.md",
    "docs/guide/python.md",
];

#[test]
fn every_guide_page_is_in_the_list_of_pages_run() {
    let guide = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide");
    let mut missing: Vec<PathBuf> = std::fs::read_dir(&guide)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .filter(|p| !PAGES.iter().any(|page| p.ends_with(page)))
        .collect();
    missing.sort();
    assert!(missing.is_empty(), "add these pages to PAGES in tests/it/docs.rs: {missing:?}");
}

#[test]
fn the_docs_test_reads_commands_outputs_and_marks() {
    let dir = scratch("docs-parser");
    let page = dir.join("page.md");
    std::fs::write(
        &page,
        "text\n```text\n$ stratotether solve 'a b' \\\n    --x \"c\\\"d\"   # exit status 1\nout 1\n…\nout 3\n\n$ cargo test\n\
         cargo's\n$ stratotether wind convert era5.nc   # needs a CDS download\n```\n$ stratotether not in a block\n",
    )
    .unwrap();
    let found = commands_of(&page);
    assert_eq!(found.len(), 2, "{found:?}");
    assert_eq!(found[0].args, ["solve", "a b", "--x", "c\"d"]);
    assert_eq!(found[0].status, 1);
    assert_eq!(found[0].shown, ["out 1", "…", "out 3"]);
    assert_eq!(found[1].needs.as_deref(), Some("needs a CDS download"));
    assert!(found[1].shown.is_empty());
    let lines = |s: &str| s.lines().map(str::to_string).collect::<Vec<_>>();
    assert!(matches_shown(&found[0].shown, &lines("out 1\nout 2\nout 2b\nout 3")).is_ok());
    assert!(matches_shown(&found[0].shown, &lines("out 1\nout 3\nout 4")).is_err(), "the end is anchored");
    assert!(matches_shown(&found[0].shown, &lines("out 0\nout 1\nout 3")).is_err(), "the start is anchored");
    assert!(matches_shown(&lines("a\nb"), &lines("a\nb\nc")).is_err(), "a full block is the whole output");
    assert!(matches_shown(&lines("…\nb\n…"), &lines("a\nb\nc")).is_ok());
    assert!(matches_shown(&lines("…\nc\n…\nb\n…"), &lines("a\nb\nc")).is_err(), "pieces in order");
}

macro_rules! page_tests {
    ($($name:ident => $page:literal,)*) => {
        $(
            #[test]
            fn $name() {
                run_page($page);
            }
        )*
        #[test]
        fn every_page_has_its_test() {
            let tested: &[&str] = &[$($page),*];
            for page in PAGES {
                assert!(tested.contains(page), "{page} has no test in tests/it/docs.rs");
            }
        }
    };
}

page_tests! {
    readme => "README.md",
    guide_index => "docs/guide/README.md",
    guide_replay => "docs/guide/replay.md",
    guide_foxglove => "docs/guide/foxglove.md",
    guide_launch => "docs/guide/launch.md",
    guide_dynamics => "docs/guide/dynamics.md",
    guide_design => "docs/guide/design.md",
    guide_gas => "docs/guide/gas.md",
    guide_wind_data => "docs/guide/wind-data.md",
    guide_report => "docs/guide/report.md",
    guide_library => "docs/guide/library.md",
    guide_plans => "docs/guide/plans.md",
    guide_climatology => "docs/guide/climatology.md",
    guide_limits => "docs/guide/limits.md",
    guide_safety => "docs/guide/safety.md",
    guide_verification => "docs/guide/verification.md",
    guide_python => "docs/guide/python.md",
}

/// docs/model.md §2 states how far the paper's fitted density is from the ideal-gas law in the
/// US-1976 pressure and temperature: p − ρ_fit·R_d·T, the pressure a gas filled "just full" by the
/// fitted density lacks. The figures it quotes (`-- --nocapture` prints them).
#[test]
fn the_fitted_density_and_the_us1976_pressure_differ_as_the_model_page_says() {
    use stratotether::physics::atmosphere::{
        paper_density_kg_m3, us1976_pressure_pa, us1976_temperature_k, DRY_AIR_GAS_CONSTANT_J_KG_K,
    };
    let gap_pa =
        |h: f64| us1976_pressure_pa(h) - paper_density_kg_m3(h) * DRY_AIR_GAS_CONSTANT_J_KG_K * us1976_temperature_k(h);
    let relative = |h: f64| gap_pa(h) / us1976_pressure_pa(h);
    for h in [11_000.0, 20_000.0, 25_000.0, 30_000.0] {
        println!("{h} m: p − ρ_fit·R_d·T = {:.1} Pa ({:.2} % of p)", gap_pa(h), 100.0 * relative(h));
    }
    assert!((4.5..5.7).contains(&gap_pa(20_000.0)), "{}", gap_pa(20_000.0));
    assert!((13.8..15.0).contains(&gap_pa(30_000.0)), "{}", gap_pa(30_000.0));
    assert!((0.0115..0.0125).contains(&relative(30_000.0)), "{}", relative(30_000.0));
}
