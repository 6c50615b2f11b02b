//! The viewer's render thread: it owns the [`Engine`], so that a slow
//! frame or a tree build never freezes the window.
//!
//! In: [`Request`]s from the window. Out: [`Reply`]s, each followed by a
//! call of the window's `wake` (which wakes the event loop).
//!
//! What holds: requests are handled in order, except that of several
//! waiting renders only the newest is made (older ones are stale views);
//! a save always renders its own picture at full quality; once the
//! [`Worker`] stops, the thread makes no more renders but finishes the
//! request in hand and any waiting save, drops its engine and ends.
//! A volume view's render says whether it cast the retina and how long
//! that took (an orbit, an opacity, the depth cue or a new size only
//! composites the last one).
//!
//! Why stopping waits: the graphics driver (Mesa's lavapipe, say) is
//! unloaded when the last engine is dropped, and a process that exits
//! while another thread does that may call a handler already unmapped.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::ir::{Camera, Scene, ViewMode};
use crate::render::engine::{Backend, Engine, EngineError};
use crate::render::{Overrides, Picture};

/// How a picture is wanted.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Quality {
    /// Reduced resolution while the user drags.
    Preview,
    /// The picture area's own size.
    Full,
}

/// One picture to render.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RenderJob {
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    pub quality: Quality,
    pub view: ViewMode,
    /// The volume view's retina side.
    pub retina: u32,
    /// The volume view's orbit (yaw, pitch), in radians.
    pub orbit: (f64, f64),
    /// The volume view's opacity per voxel side and depth cue.
    pub opacity: f64,
    pub depth_cue: bool,
    /// The picture's exposure in stops.
    pub exposure: f64,
    /// The session's count of param, setting and scene changes: a job asks
    /// for the picture of that version.
    pub version: u64,
}

/// Writes a saved view once its picture is rendered; returns the PNG's and
/// the scene's paths.
pub type SaveWriter = Box<dyn FnOnce(&Picture) -> Result<(PathBuf, PathBuf), String> + Send>;

pub enum Request {
    /// A new or reloaded scene: a fresh engine for it.
    Scene {
        scene: Arc<Scene>,
        params: Vec<f64>,
        samples: u32,
        tree_depth: u32,
    },
    /// New param values: the trees rebuild in the background.
    Params(Vec<f64>),
    Samples(u32),
    TreeDepth(u32),
    Render(RenderJob),
    Save {
        job: RenderJob,
        write: SaveWriter,
    },
}

pub enum Reply {
    /// The engine for the latest scene is ready, on this backend.
    Ready {
        backend: String,
    },
    /// A note or warning of the engine's (a fallback to the CPU, say).
    Note(String),
    Picture {
        /// Boxed: a camera is large beside the other replies.
        job: Box<RenderJob>,
        picture: Picture,
        time: Duration,
        /// The part of `time` spent casting the retina, when one was cast.
        cast: Option<Duration>,
    },
    /// The full-depth trees are in, built in this long.
    Trees(Duration),
    Saved(Result<(PathBuf, PathBuf), String>),
    /// The engine could not be made or could not render.
    Failed(String),
}

pub struct Worker {
    /// `None` once stopped: the thread sees the channel close.
    requests: Option<Sender<Request>>,
    replies: Receiver<Reply>,
    /// `None` once the thread has ended and been joined.
    thread: Option<JoinHandle<()>>,
    /// Set on stopping, so that waiting renders are skipped.
    stopping: Arc<AtomicBool>,
}

/// How long dropping a [`Worker`] waits for its thread.
pub const STOP_WAIT: Duration = Duration::from_secs(10);

/// How often a pending tree build is looked at while nothing else comes.
const TREE_POLL: Duration = Duration::from_millis(15);

impl Worker {
    pub fn start(backend: Backend, wake: impl Fn() + Send + 'static) -> Worker {
        let (requests, inbox) = mpsc::channel();
        let (outbox, replies) = mpsc::channel();
        let stopping = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stopping);
        let thread = std::thread::Builder::new()
            .name("imp4-view-render".into())
            .spawn(move || {
                let reply = |message: Reply| {
                    if outbox.send(message).is_ok() {
                        wake();
                    }
                };
                serve(backend, &inbox, &stopped, &reply);
            })
            .expect("cannot start the render thread");
        Worker {
            requests: Some(requests),
            replies,
            thread: Some(thread),
            stopping,
        }
    }

    pub fn send(&self, request: Request) {
        if let Some(requests) = &self.requests {
            let _ = requests.send(request);
        }
    }

    /// Stops the thread and waits at most `within` for it to end; true when
    /// it has (and its engine is gone). Stopping again only waits again.
    pub fn stop(&mut self, within: Duration) -> bool {
        self.stopping.store(true, Ordering::Relaxed);
        self.requests = None;
        let deadline = Instant::now() + within;
        while self.thread.as_ref().is_some_and(|t| !t.is_finished()) {
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        if let Some(thread) = self.thread.take() {
            // A panic of the thread's was already reported on stderr.
            let _ = thread.join();
        }
        true
    }

    pub fn try_recv(&self) -> Option<Reply> {
        self.replies.try_recv().ok()
    }

    /// Waits at most `timeout` for the next reply.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<Reply> {
        self.replies.recv_timeout(timeout).ok()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.stop(STOP_WAIT);
    }
}

/// The thread's loop: until the window hangs up.
fn serve(
    backend: Backend,
    inbox: &Receiver<Request>,
    stopping: &AtomicBool,
    reply: &dyn Fn(Reply),
) {
    let mut engine: Option<Engine> = None;
    loop {
        let pending = engine.as_ref().is_some_and(Engine::trees_pending);
        let first = if pending {
            match inbox.recv_timeout(TREE_POLL) {
                Ok(request) => Some(request),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        } else {
            match inbox.recv() {
                Ok(request) => Some(request),
                Err(_) => return,
            }
        };
        let mut batch: Vec<Request> = first.into_iter().collect();
        batch.extend(inbox.try_iter());
        // Only the newest of the waiting renders is still wanted.
        let newest_render = batch.iter().rposition(|r| matches!(r, Request::Render(_)));
        for (index, request) in batch.into_iter().enumerate() {
            match request {
                Request::Render(_)
                    if Some(index) != newest_render || stopping.load(Ordering::Relaxed) => {}
                request => handle(request, backend, &mut engine, reply),
            }
        }
        if let Some(engine) = &mut engine {
            if engine.poll_trees() {
                reply(Reply::Trees(engine.tree_time()));
            }
        }
    }
}

fn handle(request: Request, backend: Backend, engine: &mut Option<Engine>, reply: &dyn Fn(Reply)) {
    match request {
        Request::Scene {
            scene,
            params,
            samples,
            tree_depth,
        } => {
            // The old engine goes first, so that two never hold the GPU's memory.
            *engine = None;
            let overrides = Overrides {
                samples: Some(samples),
                tree_depth: Some(tree_depth),
                ..Overrides::default()
            };
            let tree_use = backend.tree_use();
            match Engine::new_reporting(&scene, params, overrides, backend, tree_use, &|_| {}) {
                Ok(mut made) => {
                    reply(Reply::Ready {
                        backend: made.active().to_string(),
                    });
                    made.take_notes()
                        .into_iter()
                        .for_each(|n| reply(Reply::Note(n)));
                    reply(Reply::Trees(made.tree_time()));
                    *engine = Some(made);
                }
                Err(error) => reply(Reply::Failed(error.to_string())),
            }
        }
        Request::Params(params) => {
            if let Some(engine) = engine {
                // The session sends only params whose look it has checked.
                if let Err(error) = engine.set_params(params) {
                    reply(Reply::Failed(format!("error: {error}")));
                }
            }
        }
        Request::Samples(samples) => {
            if let Some(engine) = engine {
                let samples = Some(samples);
                let overrides = Overrides {
                    samples,
                    ..*engine.overrides()
                };
                if let Err(error) = engine.set_overrides(overrides) {
                    reply(Reply::Failed(format!("error: {error}")));
                }
            }
        }
        Request::TreeDepth(depth) => {
            if let Some(engine) = engine {
                let tree_depth = Some(depth);
                let overrides = Overrides {
                    tree_depth,
                    ..*engine.overrides()
                };
                if let Err(error) = engine.set_overrides(overrides) {
                    reply(Reply::Failed(format!("error: {error}")));
                }
            }
        }
        Request::Render(job) => {
            if let Some(engine) = engine {
                let start = Instant::now();
                let rendered = cast_retina(engine, &job).and_then(|cast| {
                    let picture = engine.render(&job.camera, job.width, job.height, &|_| {})?;
                    Ok((picture, cast))
                });
                match rendered {
                    Ok((picture, cast)) => reply(Reply::Picture {
                        job: Box::new(job),
                        picture,
                        time: start.elapsed(),
                        cast,
                    }),
                    Err(error) => reply(Reply::Failed(error.to_string())),
                }
                let notes = engine.take_notes();
                if !notes.is_empty() {
                    notes.into_iter().for_each(|n| reply(Reply::Note(n)));
                    reply(Reply::Ready {
                        backend: engine.active().to_string(),
                    });
                }
            }
        }
        Request::Save { job, write } => {
            let Some(engine) = engine else {
                reply(Reply::Saved(Err(
                    "cannot save the view: the scene is not ready".into(),
                )));
                return;
            };
            let saved = set_view(engine, &job)
                .and_then(|()| engine.finish_trees().map_err(EngineError::from))
                .and_then(|()| engine.render(&job.camera, job.width, job.height, &|_| {}))
                .map_err(|e| format!("cannot save the view: {e}"))
                .and_then(|picture| write(&picture));
            reply(Reply::Saved(saved));
        }
    }
}

/// Shows `job`'s view, retina side, orbit, opacity, depth cue and exposure
/// from the next render on.
fn set_view(engine: &mut Engine, job: &RenderJob) -> Result<(), EngineError> {
    let overrides = Overrides {
        view: Some(job.view),
        retina: Some(job.retina),
        orbit: Some(job.orbit),
        opacity: Some(job.opacity),
        depth_cue: Some(job.depth_cue),
        exposure: Some(job.exposure),
        ..*engine.overrides()
    };
    Ok(engine.set_overrides(overrides)?)
}

/// Sets `job`'s view and, in the volume view, casts its retina unless the
/// engine's last one is still right; returns how long a cast took.
fn cast_retina(engine: &mut Engine, job: &RenderJob) -> Result<Option<Duration>, EngineError> {
    set_view(engine, job)?;
    if job.view == ViewMode::Slice {
        return Ok(None);
    }
    let start = Instant::now();
    // A cast reports progress (rows or tiles); reusing the last retina does not.
    let cast = AtomicBool::new(false);
    engine.retina(&job.camera, &|_| cast.store(true, Ordering::Relaxed))?;
    Ok(cast.into_inner().then(|| start.elapsed()))
}
