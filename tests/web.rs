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
//!   a fresh worker goes on with the scene, on the same backend;
//! - without `--enable-unsafe-webgpu` all of that on the CPU fallback,
//!   which says why in one line; with it (SwiftShader), every example
//!   draws on WebGPU through `?example=` and `setScene`, `render()`
//!   matches imp4c on the same pictures, "compiling shader" shows while
//!   the pipeline compiles, previews show while dragging, a lost device
//!   is replaced, and trees past a storage buffer's limit draw shallower;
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

/// imp4c's picture of `name` from the test's folder.
fn reference(out: &Path, name: &str) -> Screenshot {
    read_png(&out.join(format!("imp4c-{}.png", name.replace('/', "-"))))
}

/// `picture` is imp4c's `name` by the GPU parity tests' rule.
fn assert_matches_imp4c(out: &Path, name: &str, picture: &Value, what: &str) {
    let within = fraction_within(&png(picture), &reference(out, name));
    assert!(
        within >= 0.99,
        "{what} {name}: only {:.2}% of pixels within 2/255 of imp4c's",
        100.0 * within
    );
}

/// A drag's frames hold a reduced preview, and the drag settles on a full
/// frame of another picture.
fn assert_dragged(drag: &Value) {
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
}

/// A render past `?budget=SECONDS` stopped, the page said so, and a
/// fresh worker drew the same picture on `backend`.
fn assert_restarted(budget: &Value, seconds: u32, backend: &str) {
    let stopped = format!("stopped after {seconds} s");
    assert_eq!(budget["stopped"], stopped.as_str(), "{budget}");
    assert!(
        budget["message"].as_str().unwrap().contains(&stopped),
        "{budget}"
    );
    assert!(
        fraction_within(&png(&budget["before"]), &png(&budget["after"])) >= 0.99,
        "the page did not go on with its scene after the stop: {budget}"
    );
    assert_eq!(budget["stateBefore"]["backend"], backend, "{budget}");
    assert_eq!(budget["stateAfter"]["backend"], backend, "{budget}");
    assert_eq!(budget["errors"], json!([]), "{budget}");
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
        assert_eq!(
            seen["viaQuery"]["backend"], "cpu",
            "?example={name}: {seen}"
        );
    }

    for &(name, _, _) in COMPARED {
        let seen = &results["renders"][name];
        assert_eq!(seen["ok"], true, "{name}: {seen}");
        assert_matches_imp4c(&out, name, &seen["png"], "the CPU fallback's");
    }
    let cpu = &results["cpuState"];
    assert_eq!(cpu["backend"], "cpu", "{cpu}");
    assert_eq!(cpu["adapter"], Value::Null, "{cpu}");
    assert_eq!(
        cpu["note"], "No WebGPU adapter: drawing on the CPU, in WebAssembly.",
        "the page does not say why it draws on the CPU: {cpu}"
    );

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

    assert_dragged(&results["drag"]);
    assert_restarted(&results["budget"], 2, "cpu");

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

    let tint_skipped = results["tint"][&shaders[0]]["skipped"].as_str();
    if tint_skipped.is_none() {
        the_gpu_backend(&results["gpu"], &names, &out);
    }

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

/// What the page did on WebGPU (SwiftShader), where Chromium has an adapter.
fn the_gpu_backend(gpu: &Value, names: &[String], out: &Path) {
    let on_gpu = |state: &Value, what: &str| {
        assert_eq!(
            state["backend"], "gpu",
            "{what} did not draw on WebGPU: {state}"
        );
        assert!(
            state["adapter"].as_str().is_some_and(|a| !a.is_empty()),
            "{what}: no adapter name: {state}"
        );
        assert!(
            state["frame"]["width"].as_u64() > Some(0),
            "{what} drew nothing: {state}"
        );
    };
    for name in names {
        let seen = &gpu["examples"][name];
        on_gpu(&seen["viaQuery"], &format!("?example={name}"));
        assert_eq!(seen["viaQuery"]["ok"], true, "?example={name}: {seen}");
        assert_eq!(seen["errors"], json!([]), "{name}: page errors");
        assert_eq!(seen["viaSetScene"]["ok"], true, "setScene({name}): {seen}");
        on_gpu(&seen["afterSetScene"], &format!("setScene({name})"));
    }
    let note = gpu["examples"][&names[0]]["viaQuery"]["note"]
        .as_str()
        .unwrap();
    assert!(note.starts_with("Drawing on WebGPU: "), "{note}");

    for &(name, _, _) in COMPARED {
        let seen = &gpu["renders"][name];
        assert_eq!(seen["ok"], true, "{name}: {seen}");
        on_gpu(&seen["state"], name);
        assert_matches_imp4c(out, name, &seen["png"], "WebGPU's");
    }

    let compiling = &gpu["compiling"];
    assert_eq!(compiling["ok"], true, "{compiling}");
    assert!(
        compiling["seen"]
            .as_array()
            .unwrap()
            .iter()
            .any(|text| text.as_str().unwrap().ends_with("compiling shader…")),
        "the status line never said \"compiling shader\": {compiling}"
    );
    assert_eq!(compiling["flagged"], true, "{compiling}");
    assert_eq!(compiling["after"], false, "{compiling}");

    assert_dragged(&gpu["drag"]);
    on_gpu(&gpu["drag"]["settled"], "the drag");

    // A lost device: that picture is the CPU's, the next one a new device's.
    let lost = &gpu["lost"];
    assert_matches_imp4c(
        out,
        "hypersphere",
        &lost["lost"],
        "the picture as the device was lost,",
    );
    assert!(
        lost["lostState"]["message"]
            .as_str()
            .unwrap()
            .contains("the GPU device was lost"),
        "the page did not say the device was lost: {lost}"
    );
    on_gpu(&lost["recoveredState"], "after the device loss");
    assert_matches_imp4c(out, "hypersphere", &lost["recovered"], "the new device's");

    // Trees past a 64 KiB buffer: shallower, said so, the same picture.
    let capped = &gpu["capped"];
    on_gpu(&capped["state"], "?max-buffer=65536");
    assert!(
        capped["state"]["message"]
            .as_str()
            .unwrap()
            .contains("more than the GPU's 65536 for one buffer: drawing with trees of depth"),
        "no note on the shallower trees: {capped}"
    );
    assert_eq!(capped["errors"], json!([]), "{capped}");
    assert_matches_imp4c(out, "hypersphere", &capped["png"], "the shallower trees'");

    // The shader's compile on SwiftShader takes seconds: a longer budget.
    assert_restarted(&gpu["budget"], 10, "gpu");
    assert_eq!(gpu["errors"], json!([]), "page errors on WebGPU");
}
