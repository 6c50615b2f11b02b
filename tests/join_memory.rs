//! `imp4 join` streams (issue 25): an 8192² poster joined from eight parts
//! peaks at a tenth of its size in memory.
//!
//! A test binary of its own: Linux counts a spawned child's peak RSS from
//! its parent's peak before the exec (the child starts in the parent's
//! memory), so the parent must be a process that held little, not one
//! whose other tests decoded whole pictures.

mod common;

use std::path::Path;
use std::process::Command;

use common::decode_rgb_png as decode;

/// The peak RSS of `imp4 ARGS` in `dir`, in bytes, from `wait4`, and
/// whether it succeeded.
#[cfg(target_os = "linux")]
#[allow(clippy::zombie_processes)] // reaped by wait4, which std cannot see
fn imp4_peak_rss(args: &[&str], dir: &Path) -> (u64, bool) {
    let child = Command::new(env!("CARGO_BIN_EXE_imp4"))
        .args(args)
        .current_dir(dir)
        .spawn()
        .unwrap();
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value for wait4 to fill in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: waits for our own child, which nothing else waits for.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let success = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    // ru_maxrss is in kilobytes on Linux.
    (usage.ru_maxrss as u64 * 1024, success)
}

#[cfg(target_os = "linux")]
#[test]
fn a_join_streams_a_picture_far_larger_than_its_memory() {
    use imp4::render::image::write_png_rows;
    use imp4::render::parts::{region_tag, REGION_KEYWORD};
    use imp4::render::Region;
    use std::io::Write;

    // 8192 x 8192, 192 MiB of RGB, in 2 x 4 parts of 4096 x 2048.
    let (width, height) = (8192u32, 8192u32);
    let dir = tempfile::tempdir().unwrap();
    let mut names = Vec::new();
    for task in 0..8u32 {
        let region = Region {
            x: task % 2 * 4096,
            y: task / 2 * 2048,
            width: 4096,
            height: 2048,
        };
        let name = format!("part-{task}.png");
        let file = std::fs::File::create(dir.path().join(&name)).unwrap();
        let text = [(REGION_KEYWORD, region_tag(region, width, height))];
        write_png_rows(file, 4096, 2048, &text, |stream| {
            for row in 0..2048 {
                let shade = ((region.y + row) % 251) as u8;
                stream.write_all(&[shade, task as u8, 255 - shade].repeat(4096))?;
            }
            Ok(())
        })
        .unwrap();
        names.push(name);
    }
    let mut args = vec!["join", "-o", "poster.png"];
    args.extend(names.iter().map(String::as_str));
    let (peak, success) = imp4_peak_rss(&args, dir.path());
    assert!(success, "the join failed");
    let (w, h, pixels) = decode(&dir.path().join("poster.png"));
    assert_eq!((w, h), (width, height));
    let pixel = |x: u32, y: u32| &pixels[3 * (y * width + x) as usize..][..3];
    assert_eq!(pixel(0, 0), [0, 0, 255]);
    assert_eq!(
        pixel(4096, 2048 + 5),
        [((2048 + 5) % 251) as u8, 3, 255 - ((2048 + 5) % 251) as u8]
    );
    assert_eq!(
        pixel(8191, 8191),
        [(8191 % 251) as u8, 7, 255 - (8191 % 251) as u8]
    );
    // A tenth of the picture: a row, 8 decoders and the encoder's buffers.
    assert!(
        peak < 20 << 20,
        "the join of a 192 MiB picture peaked at {} MiB",
        peak >> 20
    );
}
