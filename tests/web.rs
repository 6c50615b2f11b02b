//! The browser playground in headless Chromium (docs/web.md): `cargo
//! xtask web` builds the site, imp4c renders the references on the CPU,
//! web/tests/browser.mjs drives the page through playwright-core and
//! writes what it saw, and this test judges it:
//! - every example loads and draws, through `?example=` and `setScene`;
//! - `imp4.render()` matches imp4c (at least 99% of pixels within 2/255)
//!   on the tiger, the hypersphere and in the volume view;
//! - a broken scene gives `imp4 check --format json`'s diagnostics and
//!   keeps the last picture, and its fix draws again;
//! - a share link and the self-contained page (from file://, offline)
//!   draw the same picture;
//! - a drag on `#picture` shows reduced previews and turns the view;
//! - a render past the page's budget (`?budget=2`) stops, says so, and
//!   the page goes on with its scene;
//! - Tint (Chromium's WGSL compiler, on SwiftShader) accepts both WGSL
//!   modules of every example, the certified one included.
//!
//! It needs the wasm32-unknown-unknown target, Node.js, web/node_modules
//! (`npm ci` in web/) and Chromium (`/usr/bin/chromium`, or
//! `IMP4_CHROMIUM`). Without one it prints SKIPPED and passes, unless
//! `IMP4_REQUIRE_BROWSER=1` (set in CI), which makes that a failure.

#![cfg(feature = "cli")]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use imp4::codegen::wgsl::{emit_sampled_wgsl, emit_wgsl};
use imp4::render::rules::wgsl_options;
use serde_json::{json, Value};

use common::viewer::{read_png, Screenshot};
use common::{check_relative, imp4_files, root};

/// The pictures compared with imp4c's: (example, width, height).
const COMPARED: &[(&str, u32, u32)] = &[
    ("tiger", 160, 120),
    ("hypersphere", 128, 96),
    ("volume/tiger_orbit", 128, 96),
];

fn required() -> bool {
    std::env::var_os("IMP4_REQUIRE_BROWSER").is_some_and(|v| v == "1")
}

fn chromium() -> PathBuf {
    std::env::var_os("IMP4_CHROMIUM")
        .map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

/// What the test needs and this machine lacks, if anything.
fn missing_tool() -> Option<String> {
    let Ok(sysroot) = Command::new("rustc").args(["--print", "sysroot"]).output() else {
        return Some("rustc".into());
    };
    let sysroot = String::from_utf8_lossy(&sysroot.stdout).trim().to_string();
    if !Path::new(&sysroot)
        .join("lib/rustlib/wasm32-unknown-unknown")
        .exists()
    {
        return Some(
            "the wasm32-unknown-unknown target (rustup target add wasm32-unknown-unknown)".into(),
        );
    }
    if Command::new("node").arg("--version").output().is_err() {
        return Some("Node.js".into());
    }
    if !root().join("web/node_modules/playwright-core").exists() {
        return Some("web/node_modules (npm ci in web/)".into());
    }
    if !chromium().exists() {
        return Some(format!("Chromium at {}", chromium().display()));
    }
    None
}

fn example_name(file: &str) -> String {
    file.trim_start_matches("examples/")
        .trim_end_matches(".imp4")
        .to_string()
}

fn run(command: &mut Command, what: &str) {
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    assert!(
        output.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn fraction_within(a: &Screenshot, b: &Screenshot) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height), "sizes differ");
    a.pixels_within(b, 2)
}

fn png(value: &Value) -> Screenshot {
    read_png(Path::new(value.as_str().expect("a PNG path")))
}

#[test]
fn the_playground_in_chromium() {
    if let Some(tool) = missing_tool() {
        assert!(!required(), "IMP4_REQUIRE_BROWSER=1, but {tool} is missing");
        eprintln!("SKIPPED: the browser tests need {tool}");
        return;
    }
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-test");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run(
        Command::new(cargo)
            .args(["xtask", "web"])
            .current_dir(root()),
        "cargo xtask web",
    );

    let mut files = imp4_files("examples");
    files.extend(imp4_files("examples/volume"));
    let mut texts = serde_json::Map::new();
    let mut shaders = Vec::new();
    for file in &files {
        let name = example_name(file);
        texts.insert(
            name.clone(),
            std::fs::read_to_string(root().join(file)).unwrap().into(),
        );
        let scene = check_relative(file).scene.expect("the example checks");
        let stem = name.replace('/', "-");
        for (kind, shader) in [
            ("all", emit_wgsl(&scene, None, &wgsl_options())),
            ("sampled", emit_sampled_wgsl(&scene, &wgsl_options())),
        ] {
            let path = out.join(format!("{stem}.{kind}.wgsl"));
            std::fs::write(&path, shader).unwrap();
            shaders.push(path.display().to_string());
        }
    }

    let mut compare = Vec::new();
    for &(name, width, height) in COMPARED {
        let reference = out.join(format!("imp4c-{}.png", name.replace('/', "-")));
        run(
            Command::new(env!("CARGO_BIN_EXE_imp4c"))
                .current_dir(root())
                .arg(format!("examples/{name}.imp4"))
                .args(["--backend", "cpu", "--width", &width.to_string()])
                .args(["--height", &height.to_string(), "-o"])
                .arg(reference),
            "imp4c",
        );
        compare
            .push(json!({ "name": name, "width": width, "height": height, "text": texts[name] }));
    }

    let fixed = texts["hypersphere"].as_str().unwrap().to_string();
    let broken = fixed.replace("hypersphere(p", "hypersfere(p");
    assert_ne!(broken, fixed);
    let names: Vec<String> = texts.keys().cloned().collect();
    let job = json!({
        "site": root().join("target/web").display().to_string(),
        "out": out.display().to_string(),
        "chromium": chromium().display().to_string(),
        "examples": names,
        "exampleTexts": texts,
        "compare": compare,
        "broken": broken,
        "fixed": fixed,
        "shaders": shaders,
    });
    let job_path = out.join("job.json");
    std::fs::write(&job_path, job.to_string()).unwrap();
    run(
        Command::new("node")
            .arg(root().join("web/tests/browser.mjs"))
            .arg(job_path),
        "web/tests/browser.mjs",
    );
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    eprintln!("browser timings: {}", results["timings"]);

    for name in &names {
        let seen = &results["examples"][name];
        assert_eq!(seen["viaQuery"]["ok"], true, "?example={name}: {seen}");
        assert!(
            seen["viaQuery"]["frame"]["width"].as_u64() > Some(0),
            "?example={name} drew nothing: {seen}"
        );
        assert_eq!(seen["viaSetScene"]["ok"], true, "setScene({name}): {seen}");
        assert_eq!(seen["errors"], json!([]), "{name}: page errors");
    }

    for &(name, _, _) in COMPARED {
        let seen = &results["renders"][name];
        assert_eq!(seen["ok"], true, "{name}: {seen}");
        let reference = read_png(&out.join(format!("imp4c-{}.png", name.replace('/', "-"))));
        let within = fraction_within(&png(&seen["png"]), &reference);
        assert!(
            within >= 0.99,
            "{name}: only {:.2}% of pixels within 2/255 of imp4c's",
            100.0 * within
        );
    }

    let broken_seen = &results["broken"];
    assert_eq!(broken_seen["good"]["ok"], true, "{broken_seen}");
    assert_eq!(broken_seen["broken"]["ok"], false, "{broken_seen}");
    let folder = tempfile::tempdir().unwrap();
    std::fs::write(folder.path().join("scene.imp4"), broken).unwrap();
    let check = Command::new(env!("CARGO_BIN_EXE_imp4"))
        .args(["check", "--format", "json", "scene.imp4"])
        .current_dir(folder.path())
        .output()
        .unwrap();
    let expected: Value = serde_json::from_slice(&check.stdout).unwrap();
    assert!(expected.as_array().is_some_and(|a| !a.is_empty()));
    assert_eq!(
        broken_seen["broken"]["diagnostics"], expected,
        "the diagnostics differ from imp4 check's"
    );
    assert_eq!(
        broken_seen["kept"], true,
        "the broken scene changed the picture"
    );
    assert_eq!(broken_seen["brokenState"]["ok"], false);
    assert_eq!(broken_seen["fixed"]["ok"], true);
    assert_eq!(broken_seen["fixedState"]["ok"], true);

    let drag = &results["drag"];
    let frames = drag["frames"].as_array().unwrap();
    assert!(
        frames.iter().any(|f| f["preview"] == true
            && f["width"].as_u64() < drag["settled"]["frame"]["width"].as_u64()),
        "no reduced preview while dragging: {drag}"
    );
    assert_eq!(drag["settled"]["frame"]["preview"], false, "{drag}");
    let turned = fraction_within(&png(&drag["before"]), &png(&drag["after"]));
    assert!(
        turned < 0.9,
        "the drag did not change the picture ({turned})"
    );

    let budget = &results["budget"];
    assert_eq!(budget["stopped"], "stopped after 2 s", "{budget}");
    assert!(
        budget["message"]
            .as_str()
            .unwrap()
            .contains("stopped after 2 s"),
        "{budget}"
    );
    assert!(
        fraction_within(&png(&budget["before"]), &png(&budget["after"])) >= 0.99,
        "the page did not go on with its scene after the stop: {budget}"
    );

    let share = &results["share"];
    assert!(
        share["url"].as_str().unwrap().contains("#scene="),
        "{share}"
    );
    assert!(
        fraction_within(&png(&share["original"]), &png(&share["opened"])) >= 0.99,
        "{share}"
    );
    let standalone = &results["standalone"];
    assert_eq!(standalone["errors"], json!([]), "{standalone}");
    assert!(
        fraction_within(&png(&standalone["original"]), &png(&standalone["opened"])) >= 0.99,
        "the self-contained page drew another picture: {standalone}"
    );

    for shader in &shaders {
        let tint = &results["tint"][shader];
        if let Some(reason) = tint["skipped"].as_str() {
            assert!(
                !required(),
                "IMP4_REQUIRE_BROWSER=1, but Chromium has {reason} for Tint"
            );
            eprintln!("SKIPPED: Tint: {reason}");
            break;
        }
        assert_eq!(tint["errors"], json!([]), "Tint rejects {shader}");
    }
}
