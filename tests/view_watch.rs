//! Hot reload: every way an editor saves is noticed within a second, for
//! the watched files only, and the checker names the files a scene read.
//! Each test waits on a channel with a timeout, never on a sleep alone.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use imp4::check::check_file;
use imp4::view::watch::SceneWatcher;

/// How long a saved change may take to be reported.
const SHOWN_WITHIN: Duration = Duration::from_secs(1);
/// How long a change that must not be reported is waited for.
const SILENT_FOR: Duration = Duration::from_millis(300);

/// A temporary folder, a watcher whose callback sends on `changes`, and
/// the watcher watching `watched` (paths in the folder).
struct Setup {
    folder: tempfile::TempDir,
    watcher: SceneWatcher,
    changes: Receiver<()>,
}

fn setup(files: &[(&str, &str)], watched: &[&str]) -> Setup {
    let folder = tempfile::tempdir().expect("cannot make a temporary folder");
    for (name, text) in files {
        write(&folder.path().join(name), text);
    }
    let (send, changes) = mpsc::channel();
    let mut watcher = SceneWatcher::new(move || {
        let _ = send.send(());
    })
    .expect("cannot start the watcher");
    let paths: Vec<PathBuf> = watched.iter().map(|w| folder.path().join(w)).collect();
    watcher.watch(&paths).expect("cannot watch");
    Setup {
        folder,
        watcher,
        changes,
    }
}

impl Setup {
    fn path(&self, name: &str) -> PathBuf {
        self.folder.path().join(name)
    }

    /// Asserts that a change is reported within [`SHOWN_WITHIN`], and that
    /// [`SceneWatcher::take_changed`] says so once.
    fn changed(&self, what: &str) {
        match self.changes.recv_timeout(SHOWN_WITHIN) {
            Ok(()) => {}
            Err(RecvTimeoutError::Timeout) => panic!("{what}: no change within {SHOWN_WITHIN:?}"),
            Err(RecvTimeoutError::Disconnected) => panic!("{what}: the watcher stopped"),
        }
        assert!(self.watcher.take_changed(), "{what}: take_changed");
        assert!(!self.watcher.take_changed(), "{what}: take_changed twice");
    }

    /// Asserts that no change is reported within [`SILENT_FOR`].
    fn unchanged(&self, what: &str) {
        match self.changes.recv_timeout(SILENT_FOR) {
            Err(RecvTimeoutError::Timeout) => {}
            other => panic!("{what}: a change was reported ({other:?})"),
        }
        assert!(!self.watcher.take_changed(), "{what}: take_changed");
    }
}

fn write(path: &Path, text: &str) {
    if let Some(folder) = path.parent() {
        fs::create_dir_all(folder).expect("cannot make a folder");
    }
    fs::write(path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

const SCENE: &str = "const r = 1;\n";

#[test]
fn truncate_and_write_in_place_is_one_change_that_sees_the_whole_file() {
    // The callback reads the file, as the viewer's re-check will: it must
    // not run between the truncation and the write.
    let folder = tempfile::tempdir().unwrap();
    let scene = folder.path().join("scene.imp4");
    write(&scene, SCENE);
    let (send, seen) = mpsc::channel();
    let read = scene.clone();
    let mut watcher = SceneWatcher::new(move || {
        let _ = send.send(fs::read_to_string(&read).unwrap_or_default());
    })
    .unwrap();
    watcher.watch(std::slice::from_ref(&scene)).unwrap();
    {
        use std::io::Write;
        let mut file = fs::File::create(&scene).unwrap(); // truncates
        file.write_all(b"const r = ").unwrap();
        file.flush().unwrap();
        file.write_all(b"2;\n").unwrap();
    }
    let text = seen.recv_timeout(SHOWN_WITHIN).expect("no change reported");
    assert_eq!(text, "const r = 2;\n");
    assert!(watcher.take_changed());
    assert!(
        seen.recv_timeout(SILENT_FOR).is_err(),
        "one save reported twice"
    );
}

#[test]
fn a_new_file_renamed_over_the_scene_is_noticed() {
    let s = setup(&[("scene.imp4", SCENE)], &["scene.imp4"]);
    // Twice: the second save replaces the file the first one made.
    for save in 0..2 {
        write(&s.path(".scene.imp4.swp"), &format!("const r = {save};\n"));
        fs::rename(s.path(".scene.imp4.swp"), s.path("scene.imp4")).unwrap();
        s.changed(&format!("rename over, save {save}"));
    }
}

#[test]
fn vim_style_backup_and_rename_is_noticed() {
    let s = setup(&[("scene.imp4", SCENE)], &["scene.imp4"]);
    for save in 0..2 {
        fs::rename(s.path("scene.imp4"), s.path("scene.imp4~")).unwrap();
        write(&s.path("scene.imp4"), &format!("const r = {save};\n"));
        fs::remove_file(s.path("scene.imp4~")).unwrap();
        s.changed(&format!("vim's save {save}"));
    }
}

#[test]
fn delete_and_recreate_is_noticed() {
    let s = setup(&[("scene.imp4", SCENE)], &["scene.imp4"]);
    for save in 0..2 {
        fs::remove_file(s.path("scene.imp4")).unwrap();
        write(&s.path("scene.imp4"), &format!("const r = {save};\n"));
        s.changed(&format!("delete and recreate, save {save}"));
    }
}

#[test]
fn a_change_to_an_imported_file_is_noticed() {
    let mut s = setup(
        &[
            ("scene.imp4", "import \"./lib/parts\";\nconst r = k;\n"),
            ("lib/parts.imp4", "const k = 1;\n"),
        ],
        &[],
    );
    let checked = check_file(&s.path("scene.imp4")).unwrap();
    assert!(!checked.has_errors());
    s.watcher.watch(&checked.files).unwrap();
    write(&s.path("lib/parts.imp4"), "const k = 2;\n");
    s.changed("an import's change");
}

#[test]
fn other_files_in_the_folder_and_reading_the_scene_are_not_changes() {
    let s = setup(
        &[("scene.imp4", SCENE), ("other.imp4", SCENE)],
        &["scene.imp4"],
    );
    // Reading it is what a re-check does: that must not reload again.
    fs::read_to_string(s.path("scene.imp4")).unwrap();
    check_file(&s.path("scene.imp4")).unwrap();
    write(&s.path("other.imp4"), "const r = 2;\n");
    fs::rename(s.path("other.imp4"), s.path("other2.imp4")).unwrap();
    write(&s.path("scene.imp4.tmp"), SCENE);
    fs::remove_file(s.path("scene.imp4.tmp")).unwrap();
    fs::create_dir(s.path("sub")).unwrap();
    s.unchanged("other files");
}

#[test]
fn a_missing_import_created_later_is_noticed() {
    let mut s = setup(
        &[("scene.imp4", "import \"./missing\";\nconst r = k;\n")],
        &[],
    );
    let checked = check_file(&s.path("scene.imp4")).unwrap();
    assert!(checked.has_errors());
    s.watcher.watch(&checked.files).unwrap();
    write(&s.path("missing.imp4"), "const k = 1;\n");
    s.changed("a missing import created");
}

#[test]
fn an_import_in_a_missing_folder_is_noticed_after_the_folder_is() {
    let mut s = setup(
        &[("scene.imp4", "import \"./later/lib\";\nconst r = k;\n")],
        &[],
    );
    let files = check_file(&s.path("scene.imp4")).unwrap().files;
    s.watcher.watch(&files).unwrap();
    fs::create_dir(s.path("later")).unwrap();
    s.changed("the missing folder created");
    // The viewer reloads, the import is still missing, and it watches the
    // same files again: now through the new folder.
    s.watcher.watch(&files).unwrap();
    write(&s.path("later/lib.imp4"), "const k = 1;\n");
    s.changed("the import created in it");
}

#[test]
fn files_no_longer_watched_are_not_changes() {
    let mut s = setup(
        &[
            ("a.imp4", SCENE),
            ("b.imp4", SCENE),
            ("other/c.imp4", SCENE),
        ],
        &["a.imp4", "other/c.imp4"],
    );
    // `a` is in a folder still watched, `c` in one no longer watched.
    s.watcher.watch(&[s.path("b.imp4")]).unwrap();
    write(&s.path("a.imp4"), "const r = 2;\n");
    write(&s.path("other/c.imp4"), "const r = 2;\n");
    s.unchanged("files watched before");
    write(&s.path("b.imp4"), "const r = 2;\n");
    s.changed("the file watched now");
}

#[test]
fn a_dropped_watcher_has_ended_its_threads() {
    let token = Arc::new(());
    let held = Arc::clone(&token);
    let watcher = SceneWatcher::new(move || {
        let _ = &held;
    })
    .unwrap();
    assert_eq!(Arc::strong_count(&token), 2);
    drop(watcher);
    // The callback is dropped when the thread that calls it ends.
    assert_eq!(Arc::strong_count(&token), 1);
}

#[test]
fn check_file_names_every_file_the_scene_read() {
    let folder = tempfile::tempdir().unwrap();
    let root = folder.path().canonicalize().unwrap();
    write(
        &root.join("scenes/scene.imp4"),
        "import \"shapes\";\nimport \"./parts/a\";\nimport \"../common\";\nimport \"./gone\";\nconst r = ka + kb + kc;\n",
    );
    write(
        &root.join("scenes/parts/a.imp4"),
        "import \"./b\";\nimport \"../../common\";\nconst ka = kb;\n",
    );
    write(
        &root.join("scenes/parts/b.imp4"),
        "import \"shapes\";\nconst kb = 1;\n",
    );
    write(&root.join("common.imp4"), "const kc = 1;\n");
    // A detour, as a user may type it: the missing import is named from
    // the folder the detour ends in.
    let checked = check_file(&root.join("scenes/parts/../scene.imp4")).unwrap();
    let expected: Vec<PathBuf> = [
        "common.imp4",
        "scenes/gone.imp4",
        "scenes/parts/a.imp4",
        "scenes/parts/b.imp4",
        "scenes/scene.imp4",
    ]
    .iter()
    .map(|p| root.join(p))
    .collect();
    assert_eq!(checked.files, expected);
}
