//! `imp4 view` in a real window: an X server (Xvfb), a Vulkan driver
//! (lavapipe without a GPU), input from xdotool and screenshots from
//! ImageMagick's `import`. The tests skip loudly when any of them is
//! missing, unless IMP4_REQUIRE_GPU=1 (CI sets it).
//!
//! The scene is a ball off the axis: its centre (1.2, 0, 0, 0) is on the
//! right of the picture. A quarter-turn orbit (left drag to the right)
//! brings the eye round to -x, so the ball is straight ahead; a
//! quarter-turn 4D turn (right drag) makes over' = -e_x, so the slice is
//! x = 0 and misses the ball. V shows the volume view: a retina cube with
//! its grey outline, which a left drag turns.

mod common;

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::viewer::{Display, Screenshot};

const BALL: &str = "// A ball off the axis, for the viewer tests.
surface ball {
    f(x, y, z, w) = (x - 1.2)^2 + y^2 + z^2 + w^2 - 0.25;
    domain = box(-2, 2);
    material = phong { color = rgb(1, 0.8, 0.2); ka = 0.6; kd = 0.6; ks = 0; shininess = 1; };
}
camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); fov = 40deg; }
light point { position = (0, 0, 0, 5); color = rgb(1, 1, 1); }
render { width = 320; height = 240; background = rgb(0, 0, 0); samples = 64; tree_depth = 4; }
";

/// One window test at a time: three viewers rendering on lavapipe at once
/// starve each other's event loops on a small machine.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// A quarter turn at the viewer's 0.01 radians a point.
const QUARTER_TURN_POINTS: i32 = 157;

/// The running viewer, its output lines, and its window.
struct Viewer {
    child: Child,
    stdout: Receiver<String>,
    stderr: Receiver<String>,
    window: String,
    display: String,
}

impl Viewer {
    fn start(display: &Display, scene: &Path) -> Viewer {
        let mut child = Command::new(env!("CARGO_BIN_EXE_imp4"))
            .args(["view", "--backend", "gpu"])
            .arg(scene)
            .env("DISPLAY", display.name())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("imp4 view starts");
        let stdout = lines(child.stdout.take().unwrap());
        let stderr = lines(child.stderr.take().unwrap());
        let name = scene.file_name().unwrap().to_string_lossy().into_owned();
        let Some(window) = display.find_window(&name, Duration::from_secs(180)) else {
            let status = child.try_wait().ok().flatten();
            let said: Vec<String> = stderr.try_iter().collect();
            panic!(
                "no window named {name} appeared; the viewer {}, and said:\n{}",
                status.map_or("still runs".to_string(), |s| format!("ended: {s}")),
                said.join("\n")
            );
        };
        Viewer {
            child,
            stdout,
            stderr,
            window,
            display: display.name().to_string(),
        }
    }

    fn xdotool(&self, args: &[&str]) {
        let status = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &self.display)
            .status()
            .expect("xdotool runs");
        assert!(status.success(), "xdotool {args:?}");
    }

    /// Presses `key` in the viewer's window. Through XTEST, as a real
    /// keyboard would: winit ignores the synthetic events of `--window`.
    fn key(&self, key: &str) {
        self.xdotool(&["windowfocus", "--sync", &self.window]);
        self.xdotool(&["key", key]);
    }

    /// Drags with `button` (1 left, 3 right) from the picture's middle by
    /// `dx` points, in small steps as a hand would.
    fn drag(&self, button: &str, dx: i32) {
        let (x, y) = (160, 120);
        self.xdotool(&[
            "mousemove",
            "--window",
            &self.window,
            &x.to_string(),
            &y.to_string(),
        ]);
        self.xdotool(&["mousedown", button]);
        let steps = 20;
        for step in 1..=steps {
            let at = x + dx * step / steps;
            self.xdotool(&[
                "mousemove",
                "--window",
                &self.window,
                &at.to_string(),
                &y.to_string(),
            ]);
            std::thread::sleep(Duration::from_millis(20));
        }
        self.xdotool(&["mouseup", button]);
    }

    /// Takes screenshots until one satisfies `wanted` (what a user would
    /// wait for), failing after a minute with the last one's measure.
    fn until(&self, what: &str, wanted: impl Fn(usize, f64) -> bool) -> (usize, f64) {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let measured = ball(&Screenshot::take(&self.display, &self.window));
            if wanted(measured.0, measured.1) {
                return measured;
            }
            assert!(
                Instant::now() < deadline,
                "{what}: the ball is {} pixels at {:.3} of the width",
                measured.0,
                measured.1
            );
            std::thread::sleep(Duration::from_millis(300));
        }
    }

    /// Takes screenshots until one satisfies `wanted`, failing after two
    /// minutes; returns that one.
    fn until_shot(&self, what: &str, wanted: impl Fn(&Screenshot) -> bool) -> Screenshot {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let shot = Screenshot::take(&self.display, &self.window);
            if wanted(&shot) {
                return shot;
            }
            assert!(Instant::now() < deadline, "{what}: never seen");
            std::thread::sleep(Duration::from_millis(300));
        }
    }

    /// Waits for a line on `stream` that satisfies `wanted`.
    fn wait_line(stream: &Receiver<String>, wanted: impl Fn(&str) -> bool, what: &str) -> String {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match stream.recv_timeout(left) {
                Ok(line) if wanted(&line) => return line,
                Ok(_) => {}
                Err(_) => panic!("no line: {what}"),
            }
        }
    }

    fn quit(mut self, key: &str) {
        self.key(key);
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                assert!(
                    status.success(),
                    "the viewer exits with 0 on {key}: {status}"
                );
                return;
            }
            assert!(
                Instant::now() < deadline,
                "the viewer did not quit on {key}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn lines(stream: impl Read + Send + 'static) -> Receiver<String> {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            if send.send(line).is_err() {
                break;
            }
        }
    });
    receive
}

/// The ball's pixels in the picture area: how many, and their mean column
/// as a fraction of the picture's width. The gizmo's corner (top left) is
/// left out.
fn ball(shot: &Screenshot) -> (usize, f64) {
    let (width, height) = (320, 240);
    let mut count = 0;
    let mut sum = 0.0;
    for y in 0..height.min(shot.height) {
        for x in 0..width.min(shot.width) {
            if x < 110 && y < 110 {
                continue;
            }
            let [r, g, b] = shot.pixel(x, y);
            if u32::from(r) + u32::from(g) > 300 && b < 150 {
                count += 1;
                sum += f64::from(x);
            }
        }
    }
    (count, sum / count.max(1) as f64 / f64::from(width))
}

/// The picture area's pixels, but the gizmo's corner.
fn picture_pixels(shot: &Screenshot) -> impl Iterator<Item = (u32, u32)> + '_ {
    (0..240.min(shot.height))
        .flat_map(move |y| (0..320.min(shot.width)).map(move |x| (x, y)))
        .filter(|&(x, y)| x >= 110 || y >= 110)
}

/// How many pixels of the picture are the volume view's outline: a light
/// grey (0.6 of white over the black background, about 203 in sRGB).
fn outline(shot: &Screenshot) -> usize {
    picture_pixels(shot)
        .filter(|&(x, y)| {
            let [r, g, b] = shot.pixel(x, y);
            let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
            lo > 120 && hi - lo < 12
        })
        .count()
}

/// The fraction of the picture's pixels that differ between two shots.
fn changed(a: &Screenshot, b: &Screenshot) -> f64 {
    let (mut count, mut differ) = (0, 0);
    for (x, y) in picture_pixels(a) {
        count += 1;
        let (p, q) = (a.pixel(x, y), b.pixel(x, y));
        if p.iter().zip(&q).any(|(p, q)| p.abs_diff(*q) > 24) {
            differ += 1;
        }
    }
    f64::from(differ) / f64::from(count.max(1))
}

/// `imp4c SAVED` on the GPU draws the saved `png` (99% of the pixels within
/// 2/255), which it returns.
fn assert_reproduced_on_the_gpu(saved: &Path, png: &Path, folder: &Path) -> Screenshot {
    let reproduced = folder.join("x.png");
    let status = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(saved)
        .args(["--backend", "gpu", "-o"])
        .arg(&reproduced)
        .status()
        .unwrap();
    assert!(status.success());
    let (a, b) = (
        common::viewer::read_png(png),
        common::viewer::read_png(&reproduced),
    );
    assert_eq!((a.width, a.height), (b.width, b.height));
    let close = a.pixels_within(&b, 2);
    assert!(close >= 0.99, "{:.4} of the pixels agree", close);
    a
}

fn scene_folder() -> tempfile::TempDir {
    let folder = tempfile::tempdir().unwrap();
    std::fs::write(folder.path().join("ball.imp4"), BALL).unwrap();
    folder
}

#[test]
fn drags_turn_as_the_contract_says_and_keys_reset_and_quit() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(display) = Display::start() else {
        return;
    };
    let folder = scene_folder();
    let viewer = Viewer::start(&display, &folder.path().join("ball.imp4"));
    let on_the_right = |count: usize, column: f64| count > 200 && column > 0.65;
    viewer.until("the ball starts on the right", on_the_right);

    viewer.drag("1", QUARTER_TURN_POINTS);
    viewer.until(
        "a quarter orbit brings the ball to the middle",
        |count, column| count > 200 && (column - 0.5).abs() < 0.12,
    );

    viewer.key("r");
    viewer.until("R resets the camera", on_the_right);

    viewer.drag("3", QUARTER_TURN_POINTS);
    viewer.until("a quarter 4D turn slices past the ball", |count, _| {
        count < 20
    });

    viewer.key("Home");
    viewer.until("Home resets the camera", on_the_right);
    viewer.quit("Escape");
}

#[test]
fn a_saved_view_is_reproduced_by_imp4c() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(display) = Display::start() else {
        return;
    };
    let folder = scene_folder();
    let scene = folder.path().join("ball.imp4");
    let viewer = Viewer::start(&display, &scene);
    let (_, start) = viewer.until("the ball shows", |count, _| count > 200);
    viewer.drag("1", 60);
    viewer.until("the ball turns", |count, column| {
        count > 200 && column < start - 0.03
    });
    viewer.key("F12");
    let line = Viewer::wait_line(&viewer.stdout, |l| l.starts_with("saved "), "saved ...");
    let png = folder.path().join("ball-view-001.png");
    let saved = folder.path().join("ball-view-001.imp4");
    assert_eq!(line, format!("saved {} {}", png.display(), saved.display()));
    assert_reproduced_on_the_gpu(&saved, &png, folder.path());

    viewer.key("F12");
    let line = Viewer::wait_line(&viewer.stdout, |l| l.starts_with("saved "), "second save");
    assert!(line.contains("ball-view-002.png"), "{line}");
    viewer.quit("q");
}

#[test]
fn edits_reload_errors_keep_the_window_and_a_fix_recovers() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(display) = Display::start() else {
        return;
    };
    let folder = scene_folder();
    let scene = folder.path().join("ball.imp4");
    let mut viewer = Viewer::start(&display, &scene);
    let (before, _) = viewer.until("the ball shows", |count, _| count > 200);

    // An editor that writes a new file and renames it over the old one.
    let bigger = BALL.replace("- 0.25;", "- 0.64;");
    let temporary = folder.path().join(".ball.imp4.swp");
    std::fs::write(&temporary, &bigger).unwrap();
    std::fs::rename(&temporary, &scene).unwrap();
    Viewer::wait_line(
        &viewer.stderr,
        |l| l.starts_with("note: reloaded"),
        "reload",
    );
    let bigger_ball = |count: usize, _| count > before * 2;
    let (after, _) = viewer.until("the bigger ball shows", bigger_ball);

    // An editor that truncates and writes in place, with a typo.
    std::fs::write(&scene, bigger.replace("ks = 0;", "ks = zero;")).unwrap();
    let expected = check_output(&scene);
    let first_line = expected.lines().next().unwrap().to_string();
    Viewer::wait_line(
        &viewer.stderr,
        |l| l == first_line,
        "the diagnostics on stderr",
    );
    std::thread::sleep(Duration::from_millis(500));
    // The diagnostics cover the picture's bottom; the ball's top half shows.
    viewer.until("the last good picture stays up", |count, _| count > before);
    assert!(viewer.child_alive(), "errors never close the window");

    std::fs::write(&scene, BALL).unwrap();
    Viewer::wait_line(
        &viewer.stderr,
        |l| l.starts_with("note: reloaded"),
        "recovery",
    );
    viewer.until("the fix shows", |count, _| count > 200 && count < after);
    viewer.quit("q");
}

#[test]
fn v_shows_the_volume_view_a_left_drag_orbits_it_and_its_save_is_reproduced() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(display) = Display::start() else {
        return;
    };
    let folder = tempfile::tempdir().unwrap();
    let scene = folder.path().join("ball.imp4");
    // A small retina: CI's lavapipe casts it on two cores.
    std::fs::write(
        &scene,
        BALL.replace("tree_depth = 4;", "tree_depth = 4; retina = 24;"),
    )
    .unwrap();
    let viewer = Viewer::start(&display, &scene);
    let on_the_right = |count: usize, column: f64| count > 200 && column > 0.65;
    let slice = viewer.until_shot("the ball on the right", |shot| {
        let (count, column) = ball(shot);
        on_the_right(count, column)
    });
    assert!(outline(&slice) < 50, "no cube in the slice view");

    viewer.key("v");
    let cube = viewer.until_shot("V shows the cube's outline", |shot| outline(shot) > 300);
    viewer.drag("1", 60);
    let turned = viewer.until_shot("a left drag turns the cube", |shot| {
        outline(shot) > 300 && changed(shot, &cube) > 0.01
    });

    viewer.key("F12");
    let line = Viewer::wait_line(&viewer.stdout, |l| l.starts_with("saved "), "saved ...");
    let png = folder.path().join("ball-view-001.png");
    let saved = folder.path().join("ball-view-001.imp4");
    assert_eq!(line, format!("saved {} {}", png.display(), saved.display()));
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(
        text.contains("view = volume;") && text.contains("orbit = ("),
        "{text}"
    );
    let a = assert_reproduced_on_the_gpu(&saved, &png, folder.path());
    assert!(outline(&a) > 300, "the saved PNG is the volume view");
    assert!(
        changed(&a, &turned) < 0.05,
        "the saved PNG is what was shown"
    );

    viewer.key("v");
    viewer.until("V goes back to the slice", on_the_right);
    viewer.quit("q");
}

/// What `imp4 check` prints for `scene`.
fn check_output(scene: &Path) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_imp4"))
        .arg("check")
        .arg(scene)
        .output()
        .unwrap();
    String::from_utf8(output.stdout).unwrap()
}

impl Viewer {
    fn child_alive(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }
}
