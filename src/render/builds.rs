//! Tree builds: each surface's 16-tree for some param values, on the
//! calling thread ([`Fields::build_trees`]) or on the engine's one build
//! thread ([`Builds`]), which the engine's docs describe.
//!
//! In: the compiled fields and a [`Job`]. Out: trees, or the
//! [`TreeError`] of one that outgrew its budget. What holds: a build
//! checks its generation in its box oracle, so a stale build ends at once
//! and its trees are never installed; the thread lives as long as the
//! engine and ends with it.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;

use crate::ir::{Domain, ParamId};
use crate::tree16::{LevelProgress, Slice, Tree16, TreeError};

use super::field::CompiledField;

/// How far a tree build is: surface number `surface`, at `level`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct BuildProgress {
    pub surface: usize,
    pub level: LevelProgress,
}

/// The surfaces' compiled fields and domains: all a tree build reads, in
/// shared storage so that the engine's build thread reads the same tapes.
#[derive(Clone)]
pub(super) struct Fields {
    pub compiled: Arc<[CompiledField]>,
    pub domains: Arc<[Domain]>,
    /// The params each field reads ([`crate::ir::Field::params`]).
    pub reads: Arc<[Vec<ParamId>]>,
}

impl Fields {
    /// By surface: whether its field reads a param that differs between
    /// `old` and `new`.
    pub fn changed(&self, old: &[f64], new: &[f64]) -> Vec<bool> {
        self.reads
            .iter()
            .map(|reads| {
                reads
                    .iter()
                    .any(|p| old[p.index()].to_bits() != new[p.index()].to_bits())
            })
            .collect()
    }

    /// The 16-trees for `params` of the surfaces `wanted` says (all of
    /// them for `None`), `None` for the others. Once `cancelled` says so,
    /// the oracle discards every box, so that an unwanted build ends at
    /// once (with trees to throw away). `progress` hears how far each is.
    pub fn build_trees(
        &self,
        params: &[f64],
        depth: u32,
        wanted: Option<&[bool]>,
        slices: &[Option<Slice>],
        cancelled: &(dyn Fn() -> bool + Sync),
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Vec<Option<Tree16>>, TreeError> {
        self.compiled
            .iter()
            .zip(self.domains.iter())
            .enumerate()
            .map(|(index, (field, domain))| {
                if wanted.is_some_and(|wanted| !wanted[index]) {
                    return Ok(None);
                }
                let level = |level| {
                    progress(BuildProgress {
                        surface: index,
                        level,
                    })
                };
                let (tape, slice) = (field.value_tape(), slices[index].as_ref());
                Tree16::of_tape(domain, depth, tape, params, slice, &level, cancelled).map(Some)
            })
            .collect()
    }
}

/// A tree build asked of the build thread.
pub(super) struct Job {
    pub generation: u64,
    pub params: Vec<f64>,
    pub depth: u32,
    /// By surface, whether to build its tree.
    pub wanted: Vec<bool>,
    /// By surface, the hyperplane to build it for ([`super::TreeScope`]).
    pub slices: Vec<Option<Slice>>,
}

/// A build's trees (`Some` for those it was asked for).
pub(super) struct Built {
    pub generation: u64,
    pub trees: Result<Vec<Option<Tree16>>, TreeError>,
}

/// The background builds: a generation counter and, from the first
/// background build on, the one thread that builds.
#[derive(Default)]
pub(super) struct Builds {
    /// The newest request's number; a build of an older one is stale.
    latest: Arc<AtomicU64>,
    /// The request whose trees are wanted and not yet installed.
    pub pending: Option<u64>,
    thread: Option<BuildThread>,
}

struct BuildThread {
    jobs: mpsc::Sender<Job>,
    built: mpsc::Receiver<Built>,
    handle: JoinHandle<()>,
}

impl Builds {
    /// Makes every build under way stale, and wants none.
    pub fn cancel(&mut self) {
        self.latest.fetch_add(1, Ordering::Relaxed);
        self.pending = None;
    }

    /// Wants the `wanted` trees of `params` at `depth`, cancelling any older build.
    /// Starts `job`, numbered here.
    pub fn start(&mut self, fields: &Fields, job: Job) {
        let generation = self.latest.fetch_add(1, Ordering::Relaxed) + 1;
        self.pending = Some(generation);
        let thread = self
            .thread
            .get_or_insert_with(|| BuildThread::spawn(fields.clone(), Arc::clone(&self.latest)));
        let job = Job { generation, ..job };
        if thread.jobs.send(job).is_err() {
            // The thread is gone only if a build panicked: say so here.
            self.rethrow();
        }
    }

    /// The wanted build's trees once it is done (waiting for them when
    /// `wait`), throwing away what stale builds sent. A panic on the build
    /// thread resumes here.
    pub fn finished(&mut self, wait: bool) -> Option<Built> {
        let generation = self.pending?;
        let thread = self.thread.as_ref().expect("a pending build has a thread");
        loop {
            let built = if wait {
                thread
                    .built
                    .recv()
                    .map_err(|_| mpsc::TryRecvError::Disconnected)
            } else {
                thread.built.try_recv()
            };
            match built {
                Ok(built) if built.generation == generation => {
                    self.pending = None;
                    return Some(built);
                }
                Ok(_) => {}
                Err(mpsc::TryRecvError::Empty) => return None,
                Err(mpsc::TryRecvError::Disconnected) => self.rethrow(),
            }
        }
    }

    /// Resumes the build thread's panic on this thread.
    fn rethrow(&mut self) -> ! {
        let thread = self.thread.take().expect("a build thread");
        match thread.handle.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(()) => panic!("the tree build thread ended while the engine lives"),
        }
    }
}

impl BuildThread {
    /// The thread builds the newest job it has (older ones are stale) with
    /// the tree's own rayon parallelism, and sends the trees unless they
    /// went stale meanwhile. It ends when the engine drops `jobs`.
    fn spawn(fields: Fields, latest: Arc<AtomicU64>) -> BuildThread {
        let (jobs, inbox) = mpsc::channel::<Job>();
        let (outbox, built) = mpsc::channel();
        let handle = std::thread::Builder::new()
            .name("imp4 trees".to_string())
            .spawn(move || {
                while let Ok(mut job) = inbox.recv() {
                    while let Ok(newer) = inbox.try_recv() {
                        job = newer;
                    }
                    let generation = job.generation;
                    let stale = || latest.load(Ordering::Relaxed) != generation;
                    if stale() {
                        continue;
                    }
                    let trees = fields.build_trees(
                        &job.params,
                        job.depth,
                        Some(&job.wanted),
                        &job.slices,
                        &stale,
                        &|_| {},
                    );
                    let built = Built { generation, trees };
                    if !stale() && outbox.send(built).is_err() {
                        return;
                    }
                }
            })
            .expect("the OS starts a thread");
        BuildThread {
            jobs,
            built,
            handle,
        }
    }
}

impl Drop for Builds {
    /// Cancels the build under way and waits for the thread to end, so
    /// that no build outlives its engine.
    fn drop(&mut self) {
        if let Some(thread) = self.thread.take() {
            self.latest.fetch_add(1, Ordering::Relaxed);
            drop(thread.jobs);
            // A panic there was reported by the hook; the engine is gone.
            let _ = thread.handle.join();
        }
    }
}
