//! Render farms for real (issue 25): the scripts of docs/farm.md are the
//! files of farm/, and they run. The Slurm job arrays run on a real
//! Slurm (farm/slurm/start.sh starts a one-node cluster; .ci/run does)
//! in fresh folders: their frames and parts are byte for byte a local
//! run's, through a cancelled task, a task that fails its check, and
//! tasks whose frames overlap. The Kubernetes Indexed Job validates
//! against Kubernetes' schemas (`kubernetes-validate`, offline), and its
//! command line renders its index's frames here.
//!
//! Without a Slurm cluster (sinfo) or kubernetes-validate those tests say
//! SKIPPED and pass, unless `IMP4_REQUIRE_SLURM=1` or
//! `IMP4_REQUIRE_KUBERNETES_VALIDATE=1` (CI sets both).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(relative: &str) -> String {
    std::fs::read_to_string(root().join(relative)).unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn succeeded(output: &Output, what: &str) {
    assert!(
        output.status.success(),
        "{what}: {}{}",
        text(&output.stdout),
        text(&output.stderr)
    );
}

fn required(variable: &str) -> bool {
    std::env::var_os(variable).is_some_and(|v| v == "1")
}

/// PATH with the folder of the binaries under test first, for scripts
/// that run `imp4c` and `imp4`.
fn path_with_binaries() -> String {
    let binaries = Path::new(env!("CARGO_BIN_EXE_imp4c")).parent().unwrap();
    let path = std::env::var("PATH").unwrap_or_default();
    format!("{}:{path}", binaries.display())
}

fn example(name: &str) -> String {
    root().join("examples").join(name).display().to_string()
}

/// A local `imp4c --animate` run of the tiger's turn: what every farm
/// run below must equal, frame by frame, byte for byte.
fn local_frames(frames: u32, width: u32, height: u32) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(example("tiger_turn.imp4"))
        .args([
            "--animate",
            "turn=0..360deg",
            "--cyclic",
            "--backend",
            "cpu",
        ])
        .args(["--frames", &frames.to_string()])
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .args(["-o", "frames/tiger-%04d.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    succeeded(&output, "the local run");
    dir
}

/// The files in `dir`, sorted, hidden ones too.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Checks that `frames` (a folder) holds exactly frames 0 to n - 1 of
/// the local run in `local`, byte for byte, and no other frame file; a
/// killed task's hidden temporary files (`.imp4-*`) are allowed.
fn frames_equal_local(frames: &Path, local: &Path, n: u32) {
    let wanted: Vec<String> = (0..n).map(|k| format!("tiger-{k:04}.png")).collect();
    let names: Vec<String> = listing(frames)
        .into_iter()
        .filter(|name| !name.starts_with(".imp4-"))
        .collect();
    assert_eq!(names, wanted, "the frames in {}", frames.display());
    for name in &wanted {
        let farm = std::fs::read(frames.join(name)).unwrap();
        let here = std::fs::read(local.join("frames").join(name)).unwrap();
        assert!(farm == here, "{name} differs from the local run's");
    }
}

// --- The docs are the files -------------------------------------------

/// The files docs/farm.md includes, with the fence they are in.
const INCLUDED: [(&str, &str); 4] = [
    ("farm/slurm/frames.sbatch", "bash"),
    ("farm/slurm/regions.sbatch", "bash"),
    ("farm/slurm/video.sh", "bash"),
    ("farm/kubernetes/frames-job.yaml", "yaml"),
];

#[test]
fn the_docs_include_the_farm_scripts_verbatim() {
    let docs = read("docs/farm.md");
    for (file, fence) in INCLUDED {
        let block = format!("```{fence}\n{}```\n", read(file));
        assert!(
            docs.contains(&block),
            "docs/farm.md does not include {file} as it is, in a ```{fence} block"
        );
    }
}

// --- Kubernetes ----------------------------------------------------------

#[test]
fn the_kubernetes_job_validates_against_kubernetes_1_29_and_a_current_one() {
    let manifest = root().join("farm/kubernetes/frames-job.yaml");
    for version in ["1.29.0", "1.37.0"] {
        let output = Command::new("kubernetes-validate")
            .args(["--strict", "-k", version])
            .arg(&manifest)
            .output();
        let Ok(output) = output else {
            if required("IMP4_REQUIRE_KUBERNETES_VALIDATE") {
                panic!(
                    "IMP4_REQUIRE_KUBERNETES_VALIDATE=1, but kubernetes-validate is not on PATH"
                );
            }
            eprintln!(
                "SKIPPED the_kubernetes_job_validates: kubernetes-validate is not on PATH \
                 (pip install kubernetes-validate)"
            );
            return;
        };
        succeeded(&output, &format!("kubernetes-validate -k {version}"));
        let said = text(&output.stdout) + &text(&output.stderr);
        assert!(
            said.contains("passed for resource job/tiger-turn"),
            "{said}"
        );
    }
}

/// The shell script of the manifest's container: the block under `args:`.
fn pod_script(manifest: &str) -> String {
    let lines: Vec<&str> = manifest.lines().collect();
    let args = lines
        .iter()
        .position(|line| line.trim() == "args:")
        .expect("the container has args");
    assert_eq!(lines[args + 1].trim(), "- |", "args is one block of text");
    let indent = |line: &str| line.len() - line.trim_start().len();
    let outer = indent(lines[args + 1]);
    let body: Vec<&str> = lines[args + 2..]
        .iter()
        .take_while(|line| line.trim().is_empty() || indent(line) > outer)
        .copied()
        .collect();
    let inner = indent(body[0]);
    body.iter()
        .map(|line| line.get(inner..).unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_kubernetes_pod_s_command_renders_its_index_s_frames_and_a_restart_skips_them() {
    let local = local_frames(24, 64, 48);
    let dir = tempfile::tempdir().unwrap();
    let script = pod_script(&read("farm/kubernetes/frames-job.yaml"));
    let output_pattern = dir.path().join("frames/tiger-%04d.png");
    let pod = || {
        Command::new("/bin/sh")
            .args(["-c", &script])
            .env("PATH", path_with_binaries())
            .env("JOB_COMPLETION_INDEX", "1")
            .env("SCENE", example("tiger_turn.imp4"))
            .env("FRAMES", "24")
            .env("PER_INDEX", "6")
            .env("WIDTH", "64")
            .env("HEIGHT", "48")
            .env("OUTPUT", &output_pattern)
            .env("RAYON_NUM_THREADS", "2")
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let first = pod();
    succeeded(&first, "the pod's command");
    assert!(first.stdout.is_empty(), "{}", text(&first.stdout));
    let log = text(&first.stderr);
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 7, "{log}");
    for (line, k) in lines.iter().zip(6..12) {
        let time = line.strip_prefix(&format!("frame {k}: ")).expect(&log);
        let seconds = time.strip_suffix(" s").expect(&log);
        assert!(seconds.parse::<f64>().is_ok(), "{log}");
    }
    assert!(lines[6].starts_with("done: 6 frames, 0 skipped, "), "{log}");
    for k in 6..12 {
        let name = format!("tiger-{k:04}.png");
        let farm = std::fs::read(dir.path().join("frames").join(&name)).unwrap();
        assert!(farm == std::fs::read(local.path().join("frames").join(&name)).unwrap());
    }
    assert_eq!(listing(&dir.path().join("frames")).len(), 6);

    let restarted = pod();
    succeeded(&restarted, "the restarted pod");
    let log = text(&restarted.stderr);
    let skipped: String = (6..12)
        .map(|k| format!("frame {k}: skipped, its file exists\n"))
        .collect();
    assert_eq!(
        log,
        format!(
            "{skipped}note: every frame's files exist already (--skip-existing)\n\
             done: 0 frames, 6 skipped, {}\n",
            log.rsplit(", ").next().unwrap().trim_end()
        )
    );
}

// --- Slurm ---------------------------------------------------------------

/// Whether a Slurm cluster answers with a node that can run jobs; if not,
/// a failure under `IMP4_REQUIRE_SLURM=1`, else a loud skip.
fn slurm_is_up(test: &str) -> bool {
    let states = Command::new("sinfo").args(["-h", "-o", "%t"]).output();
    let up = states.as_ref().is_ok_and(|output| {
        output.status.success()
            && text(&output.stdout)
                .lines()
                .any(|state| matches!(state.trim(), "idle" | "mix" | "alloc"))
    });
    if !up {
        let why = match &states {
            Ok(output) => format!("sinfo says {}", text(&output.stderr).trim()),
            Err(error) => format!("no sinfo: {error}"),
        };
        if required("IMP4_REQUIRE_SLURM") {
            panic!("IMP4_REQUIRE_SLURM=1, but no Slurm node is up ({why})");
        }
        eprintln!("SKIPPED {test}: no Slurm cluster ({why}); farm/slurm/start.sh starts one");
    }
    up
}

/// The longest a job below may take, queueing included.
const JOB_LIMIT: Duration = Duration::from_secs(600);

/// `sbatch --parsable FLAGS farm/slurm/SCRIPT` in `dir` with `env`: the
/// job's id.
fn sbatch(dir: &Path, script: &str, flags: &[&str], env: &[(&str, String)]) -> String {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(flags)
        .arg(root().join("farm/slurm").join(script))
        .env("PATH", path_with_binaries())
        .envs(env.iter().map(|(k, v)| (k, v)))
        .current_dir(dir)
        .output()
        .unwrap();
    succeeded(&output, "sbatch");
    let id = text(&output.stdout);
    id.trim().split(';').next().unwrap().to_string()
}

/// Each array task's state as `scontrol show job` says it, by task id.
fn task_states(job: &str) -> BTreeMap<u32, String> {
    let output = Command::new("scontrol")
        .args(["show", "job", "-o", job])
        .output()
        .unwrap();
    succeeded(&output, "scontrol show job");
    let field = |line: &str, name: &str| {
        line.split_whitespace()
            .find_map(|word| word.strip_prefix(name))
            .map(str::to_string)
    };
    text(&output.stdout)
        .lines()
        .filter_map(|line| {
            let task = field(line, "ArrayTaskId=")?.parse().ok()?;
            let state = field(line, "JobState=")?;
            let code = field(line, "ExitCode=").unwrap_or_default();
            Some((task, format!("{state} {code}")))
        })
        .collect()
}

/// Waits, at most [`JOB_LIMIT`], until squeue lists no task of `job`
/// (pending tasks are one record there and in scontrol, `2-3`); then
/// their states.
fn wait_for(job: &str) -> BTreeMap<u32, String> {
    let start = Instant::now();
    loop {
        let queued = Command::new("squeue")
            .args(["-h", "-r", "-j", job, "-o", "%i %T"])
            .output()
            .unwrap();
        succeeded(&queued, "squeue");
        if queued.stdout.is_empty() {
            return task_states(job);
        }
        assert!(
            start.elapsed() < JOB_LIMIT,
            "job {job} is not done after {JOB_LIMIT:?}: {}",
            text(&queued.stdout)
        );
        std::thread::sleep(Duration::from_millis(250));
    }
}

fn completed(tasks: std::ops::Range<u32>) -> BTreeMap<u32, String> {
    tasks.map(|k| (k, "COMPLETED 0:0".to_string())).collect()
}

/// The log of task `task` of `job`, as the scripts name it.
fn task_log(dir: &Path, name: &str, job: &str, task: u32) -> String {
    std::fs::read_to_string(dir.join(format!("{name}_{job}_{task}.log"))).unwrap_or_default()
}

/// The environment of frames.sbatch for 24 frames of `width` x `height`,
/// 6 a task.
fn frames_env(width: u32, height: u32) -> Vec<(&'static str, String)> {
    vec![
        ("SCENE", example("tiger_turn.imp4")),
        ("FRAMES", "24".to_string()),
        ("PER_TASK", "6".to_string()),
        ("WIDTH", width.to_string()),
        ("HEIGHT", height.to_string()),
    ]
}

#[test]
fn the_frames_array_renders_the_local_run_s_frames_and_the_documented_video() {
    if !slurm_is_up("the_frames_array_renders_the_local_run_s_frames") {
        return;
    }
    let local = local_frames(24, 64, 48);
    let dir = tempfile::tempdir().unwrap();
    let job = sbatch(
        dir.path(),
        "frames.sbatch",
        &["--array=0-3"],
        &frames_env(64, 48),
    );
    assert_eq!(wait_for(&job), completed(0..4));
    frames_equal_local(&dir.path().join("frames"), local.path(), 24);
    for task in 0..4 {
        let log = task_log(dir.path(), "tiger-turn", &job, task);
        for k in 6 * task..6 * task + 6 {
            assert!(log.contains(&format!("frame {k}: ")), "task {task}: {log}");
        }
        assert!(log.contains("\ndone: 6 frames, 0 skipped, "), "{log}");
    }

    let ffmpeg = Command::new("ffmpeg").arg("-version").output();
    if !ffmpeg.is_ok_and(|output| output.status.success()) {
        if required("IMP4_REQUIRE_FFMPEG") {
            panic!("IMP4_REQUIRE_FFMPEG=1, but ffmpeg is not on PATH");
        }
        eprintln!("SKIPPED the video of the frames array: ffmpeg is not on PATH");
        return;
    }
    let video = Command::new("bash")
        .arg(root().join("farm/slurm/video.sh"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    succeeded(&video, "video.sh");
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,pix_fmt,r_frame_rate,nb_read_frames",
        ])
        .args(["-of", "default=noprint_wrappers=1", "tiger.mp4"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    succeeded(&probe, "ffprobe");
    assert_eq!(
        text(&probe.stdout),
        "codec_name=h264\nwidth=64\nheight=48\npix_fmt=yuv420p\nr_frame_rate=30/1\nnb_read_frames=24\n"
    );
}

#[test]
fn a_task_cancelled_mid_frame_and_resubmitted_completes_the_run() {
    if !slurm_is_up("a_task_cancelled_mid_frame_and_resubmitted_completes_the_run") {
        return;
    }
    // Frames that take long enough to cancel one while it renders.
    let (width, height) = (320, 240);
    let local = local_frames(24, width, height);
    let dir = tempfile::tempdir().unwrap();
    let env = frames_env(width, height);
    let job = sbatch(dir.path(), "frames.sbatch", &["--array=0-3"], &env);
    let start = Instant::now();
    // Once task 2 has rendered a frame, it is rendering its next.
    while !task_log(dir.path(), "tiger-turn", &job, 2).contains("frame 12: ") {
        assert!(start.elapsed() < JOB_LIMIT, "task 2 rendered no frame");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(100));
    let cancel = Command::new("scancel")
        .arg(format!("{job}_2"))
        .output()
        .unwrap();
    succeeded(&cancel, "scancel");
    let states = wait_for(&job);
    assert!(states[&2].starts_with("CANCELLED"), "{states:?}");
    for task in [0, 1, 3] {
        assert_eq!(states[&task], "COMPLETED 0:0", "{states:?}");
    }
    // The frames there are whole: every one is the local run's.
    let frames = dir.path().join("frames");
    let done: Vec<String> = listing(&frames)
        .into_iter()
        .filter(|name| name.starts_with("tiger-"))
        .collect();
    assert!(done.len() < 24, "task 2 finished before it was cancelled");
    for name in &done {
        let farm = std::fs::read(frames.join(name)).unwrap();
        assert!(farm == std::fs::read(local.path().join("frames").join(name)).unwrap());
    }
    let before = done
        .iter()
        .filter(|name| name.as_str() >= "tiger-0012.png" && name.as_str() <= "tiger-0017.png")
        .count();

    let again = sbatch(dir.path(), "frames.sbatch", &["--array=2"], &env);
    assert_eq!(
        wait_for(&again),
        BTreeMap::from([(2, "COMPLETED 0:0".to_string())])
    );
    frames_equal_local(&frames, local.path(), 24);
    let log = task_log(dir.path(), "tiger-turn", &again, 2);
    let last = log.lines().last().unwrap_or_default();
    assert!(
        last.starts_with(&format!("done: {} frame", 6 - before))
            && last.contains(&format!(", {before} skipped, ")),
        "{before} frames were there: {log}"
    );
}

#[test]
fn a_task_whose_frames_fail_their_check_ends_failed_and_the_others_finish() {
    if !slurm_is_up("a_task_whose_frames_fail_their_check_ends_failed") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Blue past 1 from turn = 300deg: frame 21 of 24 (315 degrees).
    let scene = read("examples/tiger_turn.imp4").replace(
        "color = rgb(0.95, 0.55, 0.15);",
        "color = rgb(0.95, 0.55, turn / 300deg);",
    );
    assert!(scene.contains("turn / 300deg"));
    let path = dir.path().join("too_blue.imp4");
    std::fs::write(&path, scene).unwrap();
    let mut env = frames_env(32, 24);
    env[0].1 = path.display().to_string();
    let job = sbatch(dir.path(), "frames.sbatch", &["--array=0-3"], &env);
    let states = wait_for(&job);
    let mut expected = completed(0..3);
    expected.insert(3, "FAILED 2:0".to_string());
    assert_eq!(states, expected);
    let log = task_log(dir.path(), "tiger-turn", &job, 3);
    assert!(
        log.starts_with("error") && log.contains("at frame 21 of --frames 24"),
        "{log}"
    );
    let names = listing(&dir.path().join("frames"));
    let wanted: Vec<String> = (0..18).map(|k| format!("tiger-{k:04}.png")).collect();
    assert_eq!(names, wanted);
}

#[test]
fn tasks_with_overlapping_frames_never_corrupt_a_frame() {
    if !slurm_is_up("tasks_with_overlapping_frames_never_corrupt_a_frame") {
        return;
    }
    let local = local_frames(24, 96, 72);
    let dir = tempfile::tempdir().unwrap();
    // By mistake, two arrays over the same frames: 4 tasks of 6 and 2 of 12.
    let env = frames_env(96, 72);
    let fours = sbatch(dir.path(), "frames.sbatch", &["--array=0-3"], &env);
    let mut twelves = env.clone();
    twelves[2].1 = "12".to_string();
    let twos = sbatch(dir.path(), "frames.sbatch", &["--array=0-1"], &twelves);
    assert_eq!(wait_for(&fours), completed(0..4));
    assert_eq!(wait_for(&twos), completed(0..2));
    frames_equal_local(&dir.path().join("frames"), local.path(), 24);
}

#[test]
fn a_still_split_by_region_across_array_tasks_joins_into_the_single_render() {
    if !slurm_is_up("a_still_split_by_region_across_array_tasks") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let single = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(example("tiger.imp4"))
        .args(["--width", "100", "--height", "70", "--backend", "cpu"])
        .args(["-o", "single.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    succeeded(&single, "the single render");
    let env = [
        ("SCENE", example("tiger.imp4")),
        ("WIDTH", "100".to_string()),
        ("HEIGHT", "70".to_string()),
        ("GRID_COLUMNS", "3".to_string()),
        ("GRID_ROWS", "2".to_string()),
    ];
    let job = sbatch(dir.path(), "regions.sbatch", &["--array=0-5"], &env);
    assert_eq!(wait_for(&job), completed(0..6));
    let log = task_log(dir.path(), "tiger-poster", &job, 4);
    assert!(log.starts_with("region 33,35,33,35 in 100x70: "), "{log}");
    // The join as the script's comment says it, glob and all.
    let join = Command::new("sh")
        .args(["-c", "imp4 join -o poster.png parts/part-*.png"])
        .env("PATH", path_with_binaries())
        .current_dir(dir.path())
        .output()
        .unwrap();
    succeeded(&join, "imp4 join");
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert!(read("poster.png") == read("single.png"));
    let parts: Vec<PathBuf> = (0..6)
        .map(|k| dir.path().join(format!("parts/part-{k:04}.png")))
        .collect();
    assert!(parts.iter().all(|part| part.exists()));
}
