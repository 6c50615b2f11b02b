//! One viewer session: the last good scene, the [`ViewState`], and what
//! has been asked of and received from the render thread.
//!
//! In: the scene file, the user's inputs (already [`Action`]s), the picture
//! area's size, and the render thread's replies. Out: render and save
//! requests, the picture to show, and the text of the panel and overlays.
//!
//! What holds:
//! - The picture always answers the newest request: while the user drags,
//!   a reduced-resolution preview sized to take about [`PREVIEW_BUDGET`],
//!   waited for in the same frame (so the picture never lags the mouse by
//!   a frame); once input has been quiet for [`SETTLE`], the full picture.
//! - In the volume view, while an input that changes the retina's rays or
//!   voxels goes on (a 4D turn, the wheel, PageUp/Down, a param or the
//!   retina side), the retina is cast at a reduced side
//!   ([`preview_retina`]); an orbit of the cube or a new opacity only
//!   composites the last retina again, whatever its side, at a reduced
//!   picture size; quiet, the full side and size.
//! - A reload that fails keeps the last good scene and picture, shows the
//!   diagnostics as `imp4 check` words them and prints them on stderr.
//! - Standard output carries only the `saved PNG_PATH IMP4_PATH` lines,
//!   and the `saved MESH_PATH` lines of exported meshes, which are made
//!   on a thread of their own ([`super::export`]) so that the picture
//!   keeps answering meanwhile; one export at a time.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::controls::Action;
use super::export::MeshExport;
use super::save::{save_view, SavedView};
use super::state::{DragKind, Input, ViewState};
use super::worker::{Quality, RenderJob, Reply, Request, Worker};
use crate::check::{check_file, Checked};
use crate::diagnostics::{colors, render as render_diagnostics, render_colored, Problem, Sources};
use crate::ir::{Look, Scene, ViewMode};
use crate::render::Picture;

pub use super::preview::{
    preview_retina, preview_size, MAX_PREVIEW_DIVISOR, MIN_PREVIEW_RETINA, PREVIEW_BUDGET, SETTLE,
};

/// A checked scene ready for the viewer, or the report of why not.
pub struct Loaded {
    pub scene: Scene,
    /// The scene file's text, as checked (what a saved view rewrites).
    pub source: String,
    /// Every file's text, for diagnostics of the look at the panel's params.
    pub sources: Sources,
    /// Every file the check read, to watch.
    pub files: Vec<PathBuf>,
}

/// Why a scene did not load: the diagnostics in `imp4 check`'s words, for
/// the panel and as standard error shows them (coloured as `--color`
/// says), and the files the check read, so that a broken import is watched.
pub struct NotLoaded {
    pub report: String,
    pub for_stderr: String,
    pub files: Vec<PathBuf>,
}

/// Checks the scene at `path`: the scene, or why not.
pub fn load(path: &Path) -> Result<Loaded, NotLoaded> {
    let checked = match check_file(path) {
        Ok(checked) => checked,
        Err(error) => {
            let message = format!("error: cannot read {}: {error}\n", path.display());
            return Err(NotLoaded {
                report: message.clone(),
                for_stderr: message,
                files: vec![path.to_path_buf()],
            });
        }
    };
    let Checked {
        sources,
        problems,
        scene,
        files,
    } = checked;
    let report = render_diagnostics(&sources, &problems);
    let has_errors = problems.iter().any(|p| !p.is_warning());
    match scene {
        Some(scene) if !has_errors => {
            // Warnings do not stop the viewer; they are said once, on stderr.
            eprint!("{}", for_stderr(&sources, &problems));
            Ok(Loaded {
                scene,
                source: sources.text(0).unwrap_or_default().to_string(),
                sources,
                files,
            })
        }
        _ if has_errors => Err(NotLoaded {
            for_stderr: for_stderr(&sources, &problems),
            report,
            files,
        }),
        _ => {
            let message = format!(
                "error: {} has nothing to draw (no surface)\n",
                path.display()
            );
            Err(NotLoaded {
                report: message.clone(),
                for_stderr: message,
                files,
            })
        }
    }
}

/// The render thread's answers as the panel shows them.
#[derive(Default)]
pub struct Status {
    pub backend: String,
    /// The last full picture's time, all of it.
    pub frame_time: Option<Duration>,
    /// The side and cast time of the last retina cast, preview or full.
    pub cast: Option<(u32, Duration)>,
    pub tree_time: Option<Duration>,
    /// Notes from the engine and the last save, newest last.
    pub messages: Vec<String>,
    /// A failure of the engine, shown over the picture.
    pub failure: Option<String>,
}

pub struct Session {
    path: PathBuf,
    scene: Arc<Scene>,
    /// The scene's look at the params last sent; params that break its
    /// rules are not sent, and the failure says why.
    look: Look,
    /// Whether `status.failure` is the look's, which good params clear.
    look_failed: bool,
    source: String,
    sources: Sources,
    pub state: ViewState,
    /// The last reload's diagnostics, while the file has errors.
    pub diagnostics: Option<String>,
    pub status: Status,
    worker: Worker,
    /// Bumped whenever something besides the camera and size changes the
    /// picture, so that a job names the picture it asks for.
    version: u64,
    sent: Sent,
    requested: Option<RenderJob>,
    /// The picture on screen and the job it answered.
    pub shown: Option<(RenderJob, Picture)>,
    /// Set when `shown` changed since the window last took it.
    pub fresh: bool,
    last_input: Option<Instant>,
    /// The last input that changes the retina's voxels.
    last_cast_input: Option<Instant>,
    costs: Costs,
    saving: bool,
    /// The export under way: its result comes back here.
    export: Option<std::sync::mpsc::Receiver<Result<PathBuf, String>>>,
    pub quit: bool,
    /// The files the last check read, to watch.
    watched: Vec<PathBuf>,
}

/// Measured render costs, for sizing previews; 0 before any measure.
#[derive(Default)]
struct Costs {
    /// A slice view's picture.
    seconds_per_pixel: f64,
    /// Compositing a retina, per picture pixel.
    composite_seconds_per_pixel: f64,
    /// Casting a retina.
    seconds_per_voxel: f64,
}

/// Halfway from the old measure to the new one, to smooth out noise.
fn smoothed(old: &mut f64, measured: f64) {
    *old = if *old == 0.0 {
        measured
    } else {
        0.5 * (*old + measured)
    };
}

/// What the render thread was last told besides jobs.
#[derive(Default, PartialEq)]
struct Sent {
    params: Vec<f64>,
    samples: u32,
    tree_depth: u32,
}

impl Session {
    pub fn new(path: PathBuf, loaded: Loaded, worker: Worker) -> Session {
        let state = ViewState::new(&loaded.scene);
        let mut session = Session {
            look: loaded.scene.default_look(),
            look_failed: false,
            watched: loaded.files,
            path,
            scene: Arc::new(loaded.scene),
            source: loaded.source,
            sources: loaded.sources,
            state,
            diagnostics: None,
            status: Status::default(),
            worker,
            version: 0,
            sent: Sent::default(),
            requested: None,
            shown: None,
            fresh: false,
            last_input: None,
            last_cast_input: None,
            costs: Costs::default(),
            saving: false,
            export: None,
            quit: false,
        };
        session.send_scene();
        session
    }

    /// Stops the render thread, waiting at most `within`; true when it has
    /// ended (see [`Worker::stop`]).
    pub fn stop_rendering(&mut self, within: Duration) -> bool {
        self.worker.stop(within)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The files to watch: those the last check read.
    pub fn watched(&self) -> &[PathBuf] {
        &self.watched
    }

    /// The look at the params last sent.
    pub fn look(&self) -> &Look {
        &self.look
    }

    /// What the render thread should have now.
    fn wanted(&self) -> Sent {
        Sent {
            params: self.state.param_values(),
            samples: self.state.samples,
            tree_depth: self.state.tree_depth,
        }
    }

    /// Takes the look at `params`, and with it the home camera; false,
    /// with the failure shown, when the params break a rule of the look.
    fn follow_look(&mut self, params: &[f64]) -> bool {
        match self.scene.look(params) {
            Ok(look) => {
                self.state.set_home(&look);
                self.look = look;
                if self.look_failed {
                    self.status.failure = None;
                    self.look_failed = false;
                }
                true
            }
            Err(error) => {
                let problem = Problem::look(&self.scene, error, params, "with the panel's");
                let report = render_diagnostics(&self.sources, std::slice::from_ref(&problem));
                eprint!("{}", for_stderr(&self.sources, &[problem]));
                self.status.failure = Some(report);
                self.look_failed = true;
                false
            }
        }
    }

    fn send_scene(&mut self) {
        self.version += 1;
        self.sent = self.wanted();
        if !self.follow_look(&self.sent.params.clone()) {
            // A reload kept param values the new scene's look refuses.
            for slider in &mut self.state.params {
                slider.value = slider.default;
            }
            self.sent = self.wanted();
            self.follow_look(&self.sent.params.clone());
        }
        self.worker.send(Request::Scene {
            scene: Arc::clone(&self.scene),
            params: self.sent.params.clone(),
            samples: self.sent.samples,
            tree_depth: self.sent.tree_depth,
        });
    }

    /// Does what the user asked.
    pub fn act(&mut self, action: Action, area: [u32; 2]) {
        match action {
            Action::Input(input) => {
                // Continuous inputs preview; steps (keys, buttons) draw in
                // full, but for the retina, which a held PageUp would
                // otherwise cast in full at every repeat.
                let continuous = matches!(
                    input,
                    Input::Drag { .. }
                        | Input::Wheel { .. }
                        | Input::SetParam { .. }
                        | Input::SetAngle { .. }
                        | Input::SetOrbit { .. }
                        | Input::SetOpacity(_)
                        | Input::SetRetina(_)
                );
                let casts = matches!(
                    input,
                    Input::Drag {
                        kind: DragKind::Orbit | DragKind::Turn4,
                        ..
                    } | Input::Wheel { .. }
                        | Input::Hyperplane { .. }
                        | Input::SetParam { .. }
                        | Input::SetAngle { .. }
                        | Input::SetRetina(_)
                );
                let now = Instant::now();
                if continuous {
                    self.last_input = Some(now);
                }
                if casts {
                    self.last_cast_input = Some(now);
                }
                self.state.apply(input);
            }
            Action::Save => self.save(area),
            Action::ExportMesh => self.export_mesh(),
            Action::Quit => self.quit = true,
        }
    }

    /// Re-checks the scene after its files changed; [`Session::watched`]
    /// then lists the files to watch.
    pub fn reload(&mut self) {
        match load(&self.path) {
            Ok(loaded) => {
                self.state = self.state.reloaded(&loaded.scene);
                self.scene = Arc::new(loaded.scene);
                self.source = loaded.source;
                self.sources = loaded.sources;
                self.diagnostics = None;
                self.status.failure = None;
                eprintln!("note: reloaded {}", self.path.display());
                self.send_scene();
                self.watched = loaded.files;
            }
            Err(NotLoaded {
                report,
                for_stderr,
                files,
            }) => {
                eprint!("{for_stderr}");
                self.diagnostics = Some(report);
                // A file caught half-saved may read as missing: keep watching
                // what the last good check read as well.
                for file in files {
                    if !self.watched.contains(&file) {
                        self.watched.push(file);
                    }
                }
            }
        }
    }

    /// The frame's work: replies in, settings and the right job out.
    /// Returns how soon the window should draw again, if it must.
    pub fn update(&mut self, area: [u32; 2]) -> Option<Duration> {
        self.take_replies();
        let sent = self.wanted();
        if sent != self.sent {
            if sent.params != self.sent.params && self.follow_look(&sent.params) {
                self.worker.send(Request::Params(sent.params.clone()));
            }
            if sent.samples != self.sent.samples {
                self.worker.send(Request::Samples(sent.samples));
            }
            if sent.tree_depth != self.sent.tree_depth {
                self.worker.send(Request::TreeDepth(sent.tree_depth));
            }
            self.sent = sent;
            self.version += 1;
        }
        if area[0] == 0 || area[1] == 0 {
            return None;
        }
        let recent = |input: Option<Instant>| input.is_some_and(|t| t.elapsed() < SETTLE);
        let casting = recent(self.last_cast_input);
        let interacting = casting || recent(self.last_input);
        let job = self.job(area, interacting, casting);
        if self.requested != Some(job) {
            self.requested = Some(job);
            self.worker.send(Request::Render(job));
            if job.quality == Quality::Preview {
                self.wait_for(job);
            }
        }
        interacting.then_some(SETTLE)
    }

    /// The job for the current state: a preview while interacting (when
    /// the full picture would be slow), else the full picture. In the
    /// volume view, while `casting` the retina side is reduced too, and
    /// while only orbiting it stays what it was.
    fn job(&self, area: [u32; 2], interacting: bool, casting: bool) -> RenderJob {
        let view = self.state.view;
        let full = RenderJob {
            camera: self.state.camera(),
            width: area[0],
            height: area[1],
            quality: Quality::Full,
            view,
            retina: self.state.retina,
            orbit: self.state.orbit(),
            opacity: self.state.opacity(),
            depth_cue: self.state.depth_cue,
            exposure: self.state.exposure,
            version: self.version,
        };
        if !interacting {
            return full;
        }
        let (picture_cost, retina) = match view {
            ViewMode::Slice => (self.costs.seconds_per_pixel, full.retina),
            ViewMode::Volume if casting => (
                self.costs.composite_seconds_per_pixel,
                preview_retina(full.retina, self.costs.seconds_per_voxel),
            ),
            ViewMode::Volume => (
                self.costs.composite_seconds_per_pixel,
                // The retina cast last, so that an orbit or an opacity
                // only composites.
                self.requested
                    .filter(|job| job.view == ViewMode::Volume)
                    .map_or(full.retina, |job| job.retina.min(full.retina)),
            ),
        };
        let [width, height] = preview_size(area, picture_cost);
        if [width, height] == area && retina == full.retina {
            return full;
        }
        RenderJob {
            width,
            height,
            retina,
            quality: Quality::Preview,
            ..full
        }
    }

    /// Waits a little for `job`'s picture, so that this frame shows it.
    fn wait_for(&mut self, job: RenderJob) {
        let deadline = Instant::now() + 2 * PREVIEW_BUDGET;
        while let Some(left) = deadline.checked_duration_since(Instant::now()) {
            let Some(reply) = self.worker.recv_timeout(left) else {
                return;
            };
            let done = matches!(&reply, Reply::Picture { job: j, .. } if **j == job);
            self.take(reply);
            if done {
                return;
            }
        }
    }

    fn take_replies(&mut self) {
        while let Some(reply) = self.worker.try_recv() {
            self.take(reply);
        }
        let exported = self.export.as_ref().map(|r| r.try_recv());
        match exported {
            Some(Ok(result)) => {
                self.export = None;
                self.report_saved(result.map(|path| (format!("saved {}", path.display()), path)));
            }
            Some(Err(std::sync::mpsc::TryRecvError::Disconnected)) => self.export = None,
            _ => {}
        }
    }

    /// Whether a mesh export is under way.
    pub fn exporting(&self) -> bool {
        self.export.is_some()
    }

    /// Exports the slice the picture shows, on a thread of its own.
    fn export_mesh(&mut self) {
        if self.export.is_some() {
            return;
        }
        let export = MeshExport::new(
            &self.path,
            Arc::clone(&self.scene),
            self.state.param_values(),
            self.state.camera(),
        );
        let (send, receive) = std::sync::mpsc::channel();
        match export {
            Ok(export) => {
                std::thread::spawn(move || {
                    let _ = send.send(export.write());
                });
                self.export = Some(receive);
            }
            Err(error) => self.report_saved(Err(error)),
        }
    }

    /// Prints a save's `line` on stdout and shows `saved PATH` in the
    /// panel, or the error on stderr and in the panel.
    fn report_saved(&mut self, result: Result<(String, PathBuf), String>) {
        match result {
            Ok((line, path)) => {
                let mut stdout = std::io::stdout().lock();
                let _ = writeln!(stdout, "{line}");
                let _ = stdout.flush();
                self.status
                    .messages
                    .push(format!("saved {}", path.display()));
            }
            Err(error) => {
                let message = format!("error: {error}");
                eprintln!("{message}");
                self.status.messages.push(message);
            }
        }
    }

    fn take(&mut self, reply: Reply) {
        match reply {
            Reply::Ready { backend } => self.status.backend = backend,
            Reply::Note(note) => {
                eprintln!("{note}");
                self.status.messages.push(note);
            }
            Reply::Picture {
                job,
                picture,
                time,
                cast,
            } => {
                let pixels = (f64::from(job.width) * f64::from(job.height)).max(1.0);
                match job.view {
                    ViewMode::Slice => smoothed(
                        &mut self.costs.seconds_per_pixel,
                        time.as_secs_f64() / pixels,
                    ),
                    ViewMode::Volume => {
                        let cast_time = cast.unwrap_or_default();
                        let composite = time.saturating_sub(cast_time).as_secs_f64() / pixels;
                        smoothed(&mut self.costs.composite_seconds_per_pixel, composite);
                        if let Some(cast) = cast {
                            let voxels = f64::from(job.retina).powi(3);
                            smoothed(
                                &mut self.costs.seconds_per_voxel,
                                cast.as_secs_f64() / voxels,
                            );
                            self.status.cast = Some((job.retina, cast));
                        }
                    }
                }
                if job.quality == Quality::Full {
                    self.status.frame_time = Some(time);
                }
                self.shown = Some((*job, picture));
                self.fresh = true;
            }
            Reply::Trees(time) => self.status.tree_time = Some(time),
            Reply::Saved(result) => {
                self.saving = false;
                self.report_saved(result.map(|(png, scene)| {
                    let line = format!("saved {} {}", png.display(), scene.display());
                    (line, png)
                }));
            }
            Reply::Failed(message) => {
                eprintln!("{message}");
                self.status.failure = Some(message);
            }
        }
    }

    /// Saves the current view at the picture area's size, at full quality.
    fn save(&mut self, area: [u32; 2]) {
        if self.saving || area[0] == 0 || area[1] == 0 {
            return;
        }
        self.saving = true;
        let job = self.job(area, false, false);
        let view = SavedView::of(&self.state, self.scene.render.view, job.width, job.height);
        let path = self.path.clone();
        let source = self.source.clone();
        let scene = Arc::clone(&self.scene);
        self.worker.send(Request::Save {
            job,
            write: Box::new(move |picture: &Picture| {
                save_view(&path, &source, &scene, &view, picture).map_err(|e| e.to_string())
            }),
        });
    }
}

/// Problems as stderr shows them: coloured as `--color` says.
fn for_stderr(sources: &Sources, problems: &[Problem]) -> String {
    render_colored(sources, problems, colors(std::io::stderr().is_terminal()))
}
