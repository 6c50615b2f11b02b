//! docs/language.md against the settings table and the commands: the
//! tables of sections 11 and 13 are the table's own, section 16 names
//! every flag of `imp4c` and every `--emit` form, and the `imp4 info
//! --json` table names every render setting. A setting or flag added in
//! one place and not the other fails here.

#![cfg(feature = "cli")]

use clap::CommandFactory;
use imp4::cli::Imp4c;
use imp4::ir::settings::{self, markdown_table, Block};

fn language() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/language.md");
    std::fs::read_to_string(path).expect("docs/language.md")
}

/// The text of the section whose heading starts with `heading`.
fn section<'a>(docs: &'a str, heading: &str) -> &'a str {
    let start = docs
        .find(heading)
        .unwrap_or_else(|| panic!("no section {heading:?}"));
    let rest = &docs[start + heading.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    &rest[..end]
}

#[test]
fn the_camera_and_render_tables_are_the_settings_table() {
    let docs = language();
    for (heading, block) in [
        ("## 11. Camera", Block::Camera),
        ("## 13. Render settings", Block::Render),
    ] {
        let table = markdown_table(block);
        assert!(
            section(&docs, heading).contains(&table),
            "docs/language.md {heading} should hold this table, which \
             imp4::ir::settings::markdown_table writes:\n\n{table}"
        );
    }
}

#[test]
fn section_16_names_every_flag_of_imp4c_and_every_emit_form() {
    let docs = language();
    let commands = section(&docs, "## 16. The command lines");
    let command = Imp4c::command();
    for arg in command.get_arguments() {
        let Some(long) = arg.get_long() else { continue };
        if ["help", "version", "color"].contains(&long) {
            continue;
        }
        let short = arg.get_short().map(|c| format!("-{c} "));
        assert!(
            commands.contains(&format!("--{long}"))
                || short.is_some_and(|short| commands.contains(&short)),
            "section 16 does not name --{long}"
        );
    }
    let emit = command
        .get_arguments()
        .find(|arg| arg.get_long() == Some("emit"))
        .expect("--emit");
    for value in emit.get_possible_values() {
        let form = format!("--emit {}", value.get_name());
        assert!(commands.contains(&form), "section 16 does not name {form}");
    }
}

#[test]
fn every_overriding_flag_is_the_table_s() {
    let command = Imp4c::command();
    for setting in settings::RENDER {
        let Some(flag) = setting.flag else { continue };
        let arg = command
            .get_arguments()
            .find(|arg| arg.get_long() == Some(flag))
            .unwrap_or_else(|| panic!("imp4c has no --{flag} for `{}`", setting.name));
        let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
        assert_eq!(help, setting.flag_help(), "--{flag}'s help");
    }
}

#[test]
fn the_info_table_names_every_render_setting() {
    let docs = language();
    let info = section(&docs, "### `imp4 info`");
    for setting in settings::RENDER {
        let key = match setting.name {
            "orbit" => "orbit_degrees",
            name => name,
        };
        assert!(
            info.contains(&format!("`render.{key}`")) || info.contains(&format!("`.{key}`")),
            "the imp4 info table does not name render.{key}"
        );
    }
}
