//! Hot reload: notices when a file the scene was checked from is saved.
//!
//! In: the files to watch (a [`Checked`]'s [`files`]), given anew after
//! every reload, and a callback. Out: the callback, called on the watcher's
//! own thread once the events about those files have been quiet for
//! [`QUIET`] (so that a truncate and a write are one change, and the
//! re-check reads the whole file), and [`SceneWatcher::take_changed`],
//! which says whether a change came since it was last asked.
//!
//! What holds: each file's folder is watched, not the file, so that every
//! way of saving is seen: writing in place, writing another file and
//! renaming it over, vim's rename to a backup, deleting and recreating.
//! Only events that name a watched file count (or a watched folder itself,
//! moved or deleted); opening and reading one, as a re-check does, does
//! not. A file whose folder is missing is watched through its nearest
//! existing ancestor, which sees the folder appear; the reload that follows
//! passes the files again, and the folder is watched from then on. A change
//! is reported at most [`MAX_DELAY`] after its first event, however long
//! the events go on. Memory is bounded whatever number of events arrive
//! (a burst is two times, not a queue), nothing polls, and dropping the
//! watcher ends its threads before the drop returns.
//!
//! [`Checked`]: crate::check::Checked
//! [`files`]: crate::check::Checked::files

use std::collections::HashSet;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use notify::event::{AccessKind, AccessMode};
use notify::{Event, EventKind, RecommendedWatcher, RecursiveMode, Watcher};

/// How long the events about the watched files must stop before a change
/// is reported: long enough to join an editor's truncate and write, short
/// beside the second within which a saved change is to be shown.
pub const QUIET: Duration = Duration::from_millis(75);
/// The longest a change waits for quiet: a file that is written without
/// pause is still reloaded, twice a second.
pub const MAX_DELAY: Duration = Duration::from_millis(500);

/// Watches a set of files and calls back when one of them changes.
pub struct SceneWatcher {
    // Fields drop in this order, after `drop` has stopped the reporter:
    // notify's watcher, which tells its thread to stop, then the guard
    // that waits until it has.
    watcher: RecommendedWatcher,
    _notify_thread: ThreadEnd,
    shared: Arc<Shared>,
    /// The thread that waits for quiet and calls back.
    reporter: Option<JoinHandle<()>>,
}

/// What notify's thread, the reporter and the owner share.
struct Shared {
    targets: Mutex<Targets>,
    burst: Mutex<Burst>,
    /// Wakes the reporter: a burst began, or it is to stop.
    wake: Condvar,
    /// Set when a change is reported, cleared by [`SceneWatcher::take_changed`].
    changed: AtomicBool,
}

#[derive(Default)]
struct Targets {
    /// The paths whose events count: each watched file, or for a file
    /// whose folder is missing, the first missing folder on its way.
    paths: HashSet<PathBuf>,
    /// The folders watched, canonical, as notify names the paths in them.
    folders: HashSet<PathBuf>,
}

#[derive(Default)]
struct Burst {
    /// The first and the last event of the change not yet reported.
    times: Option<(Instant, Instant)>,
    stop: bool,
}

impl SceneWatcher {
    /// A watcher of no files yet, which will call `on_change` (on a thread
    /// of its own) after each change to the files that [`watch`] names.
    ///
    /// [`watch`]: SceneWatcher::watch
    pub fn new(on_change: impl Fn() + Send + 'static) -> Result<Self, WatchError> {
        let shared = Arc::new(Shared {
            targets: Mutex::default(),
            burst: Mutex::default(),
            wake: Condvar::new(),
            changed: AtomicBool::new(false),
        });
        let (alive, ended) = mpsc::channel();
        let events = Events {
            shared: Arc::clone(&shared),
            _alive: alive,
        };
        let watcher = RecommendedWatcher::new(events, notify::Config::default())
            .map_err(|error| WatchError::new(None, error))?;
        let mut this = SceneWatcher {
            watcher,
            _notify_thread: ThreadEnd(ended),
            shared,
            reporter: None,
        };
        let shared = Arc::clone(&this.shared);
        let reporter = thread::Builder::new()
            .name("imp4-watch".into())
            .spawn(move || report(&shared, &on_change))
            .map_err(|error| WatchError::new(None, notify::Error::io(error)))?;
        this.reporter = Some(reporter);
        Ok(this)
    }

    /// Watches `files` instead of the files watched so far. Call it after
    /// every reload, also one that failed (with the files of the last check
    /// that read the scene, when this one could not): that is when folders
    /// that appeared or were replaced since are watched anew. A folder
    /// watched before and still needed keeps its watch throughout, so a
    /// save made during the re-check is still reported.
    ///
    /// Every folder that can be watched is; the error names the first
    /// that could not (the system's limit on watches, say).
    pub fn watch(&mut self, files: &[PathBuf]) -> Result<(), WatchError> {
        let mut targets = Targets::default();
        for (path, folder) in files.iter().filter_map(|file| target(file)) {
            targets.paths.insert(path);
            targets.folders.insert(folder);
        }
        let folders = targets.folders.clone();
        // From here on only events about the new files count.
        let old = std::mem::replace(&mut *lock(&self.shared.targets), targets);
        for gone in old.folders.difference(&folders) {
            // Fails only for a folder notify has let go already (it was
            // deleted, and its watch with it).
            let _ = self.watcher.unwatch(gone);
        }
        let mut result = Ok(());
        for folder in &folders {
            // Also the folders watched already: a folder deleted and made
            // anew is a new one to the system, and notify leaves a watch
            // that is still good as it is.
            if let Err(error) = self.watcher.watch(folder, RecursiveMode::NonRecursive) {
                if result.is_ok() {
                    result = Err(WatchError::new(Some(folder.clone()), error));
                }
            }
        }
        result
    }

    /// Whether a change has been reported since the last call.
    pub fn take_changed(&self) -> bool {
        self.shared.changed.swap(false, Ordering::AcqRel)
    }
}

impl Drop for SceneWatcher {
    fn drop(&mut self) {
        lock(&self.shared.burst).stop = true;
        self.shared.wake.notify_one();
        if let Some(reporter) = self.reporter.take() {
            // A panic in the callback has ended the thread already; it is
            // not raised again in a drop.
            let _ = reporter.join();
        }
    }
}

/// Waits, when dropped, until notify's thread has ended: that thread owns
/// the [`Events`] handler, and with it the only sender of this channel.
struct ThreadEnd(mpsc::Receiver<()>);

impl Drop for ThreadEnd {
    fn drop(&mut self) {
        let _ = self.0.recv();
    }
}

/// The handler notify's thread calls with every event.
struct Events {
    shared: Arc<Shared>,
    _alive: mpsc::Sender<()>,
}

impl notify::EventHandler for Events {
    fn handle_event(&mut self, event: notify::Result<Event>) {
        if self.shared.concerns(&event) {
            self.shared.note(Instant::now());
        }
    }
}

impl Shared {
    fn concerns(&self, event: &notify::Result<Event>) -> bool {
        let event = match event {
            // Events may have been lost (notify could not read them, or the
            // system's queue overflowed): one of them may have been ours.
            Err(_) => return true,
            Ok(event) if event.need_rescan() => return true,
            Ok(event) => event,
        };
        // Opening and reading a file changes nothing (and the re-check
        // does both); closing it after a write ends a change.
        if matches!(event.kind, EventKind::Access(kind)
            if kind != AccessKind::Close(AccessMode::Write))
        {
            return false;
        }
        let targets = lock(&self.targets);
        // A rename names both paths: over a watched file, or away from it.
        event
            .paths
            .iter()
            .any(|path| targets.paths.contains(path) || targets.folders.contains(path))
    }

    fn note(&self, now: Instant) {
        let mut burst = lock(&self.burst);
        match &mut burst.times {
            Some((_, last)) => *last = now,
            None => {
                burst.times = Some((now, now));
                // Only a new burst wakes the reporter: during one it is
                // waiting with a timeout, and sees the later events then.
                self.wake.notify_one();
            }
        }
    }
}

/// The reporter's loop: waits for a burst of events, then for it to be
/// quiet (or [`MAX_DELAY`] old), then calls back; until told to stop.
fn report(shared: &Shared, on_change: &dyn Fn()) {
    let mut burst = lock(&shared.burst);
    while !burst.stop {
        let Some((first, last)) = burst.times else {
            burst = shared
                .wake
                .wait(burst)
                .unwrap_or_else(PoisonError::into_inner);
            continue;
        };
        let due = (last + QUIET).min(first + MAX_DELAY);
        let now = Instant::now();
        if now < due {
            burst = shared
                .wake
                .wait_timeout(burst, due - now)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
            continue;
        }
        burst.times = None;
        drop(burst);
        // Before the callback, so that whoever it wakes sees the change.
        shared.changed.store(true, Ordering::Release);
        on_change();
        burst = lock(&shared.burst);
    }
}

/// The path in a watched folder whose events count for `file`, and that
/// folder: the file and its folder, or where the folder is missing, the
/// first missing folder on the way to it and the existing one above. Both
/// canonical (notify names the paths in a folder after the folder's path),
/// `None` when no folder above the file exists.
fn target(file: &Path) -> Option<(PathBuf, PathBuf)> {
    let file = std::path::absolute(file).ok()?;
    file.ancestors().find_map(|entry| {
        let name = entry.file_name()?;
        let folder = entry.parent()?.canonicalize().ok()?;
        folder.is_dir().then(|| (folder.join(name), folder))
    })
}

/// The data behind `mutex`, also after a panic while it was held: every
/// change made under these locks leaves the data whole.
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Files that could not be watched, or a watcher that could not start.
#[derive(Debug)]
pub struct WatchError {
    /// The folder that could not be watched; `None` for the start.
    folder: Option<PathBuf>,
    error: notify::Error,
}

impl WatchError {
    fn new(folder: Option<PathBuf>, error: notify::Error) -> Self {
        // The folder is named once, by this error's message.
        let error = notify::Error {
            paths: Vec::new(),
            ..error
        };
        WatchError { folder, error }
    }
}

impl fmt::Display for WatchError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match &self.folder {
            Some(folder) => write!(
                f,
                "cannot watch {} for changes: {}",
                folder.display(),
                self.error
            ),
            None => write!(f, "cannot watch files for changes: {}", self.error),
        }
    }
}

impl std::error::Error for WatchError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}
