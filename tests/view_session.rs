//! The viewer's session without a window: a param slider that drives the
//! look moves the scene's camera, and values whose look breaks a rule are
//! refused with the error shown, until a good value clears it; the volume
//! view's cube orbit, opacity and depth cue composite the retina again
//! without casting it.

use std::f64::consts::FRAC_PI_2;
use std::time::{Duration, Instant};

use glam::DVec4;
use imp4::ir::ViewMode;
use imp4::render::Backend;
use imp4::view::controls::Action;
use imp4::view::session::{load, Session};
use imp4::view::state::{DragKind, Input};
use imp4::view::worker::{Quality, RenderJob, Worker};

const AREA: [u32; 2] = [32, 24];

#[test]
fn a_slider_that_drives_the_camera_moves_it_and_a_broken_value_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tilt.imp4");
    std::fs::write(
        &path,
        "param a = 0 in [0, 3.2];\n\
         surface s { f(p) = length(p) - 1; domain = box(-2, 2);\n\
             material = phong { color = rgb(a / 4, 0.5, 0.5); }; }\n\
         camera { from = (0, 0, a, 5); to = (0, 0, a, 0); up = (0, cos(a), 0, sin(a)); }\n\
         light point { position = (4, 4, 4, 4); }\n",
    )
    .unwrap();
    let loaded = load(&path).unwrap_or_else(|not_loaded| panic!("{}", not_loaded.report));
    let mut session = Session::new(path, loaded, Worker::start(Backend::Cpu, || {}));
    let set = |session: &mut Session, value: f64| {
        session.act(Action::Input(Input::SetParam { index: 0, value }), AREA);
        session.update(AREA);
    };

    set(&mut session, 0.3);
    let up = DVec4::new(0.0, 0.3f64.cos(), 0.0, 0.3f64.sin());
    assert_eq!(session.look().camera.up, up);
    assert_eq!(session.look().materials[0].diffuse.x, 0.075);
    let camera = session.state.camera();
    assert!(
        camera
            .from
            .abs_diff_eq(DVec4::new(0.0, 0.0, 0.3, 5.0), 1e-12),
        "the view follows the scene's camera: {camera:?}"
    );
    assert!(session.status.failure.is_none());

    set(&mut session, FRAC_PI_2);
    let failure = session
        .status
        .failure
        .clone()
        .expect("the failure is shown");
    assert!(
        failure.contains("the camera's `up` is parallel to the view direction"),
        "{failure}"
    );
    assert!(failure.contains("a = 1.5707963267948966"), "{failure}");
    assert_eq!(session.look().camera.up, up, "the last good look stays");

    set(&mut session, 0.5);
    assert!(session.status.failure.is_none(), "a good value clears it");
    assert_eq!(session.look().camera.up.w, 0.5f64.sin());
}

/// Renders until the shown picture satisfies `wanted`.
fn settle(session: &mut Session, what: &str, wanted: impl Fn(&RenderJob) -> bool) -> RenderJob {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        session.update(AREA);
        if let Some((job, _)) = &session.shown {
            if wanted(job) {
                return *job;
            }
        }
        assert!(Instant::now() < deadline, "{what}: never shown");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn the_volume_view_orbits_without_casting_and_v_goes_back_to_the_slice() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cube.imp4");
    std::fs::write(
        &path,
        "surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
         camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n\
         light point { position = (4, 4, 4, 4); }\n\
         render { view = volume; retina = 16; orbit = (10deg, 5deg); }\n",
    )
    .unwrap();
    let loaded = load(&path).unwrap_or_else(|not_loaded| panic!("{}", not_loaded.report));
    let mut session = Session::new(path, loaded, Worker::start(Backend::Cpu, || {}));
    let full = settle(&mut session, "the full volume view", |job| {
        job.view == ViewMode::Volume && job.quality == Quality::Full
    });
    assert_eq!(full.retina, 16);
    assert_eq!(full.orbit, (10f64.to_radians(), 5f64.to_radians()));
    let cast = session.status.cast.expect("the retina was cast");
    assert_eq!(cast.0, 16);

    let drag = Input::Drag {
        kind: DragKind::Cube,
        dx: 20.0,
        dy: 10.0,
    };
    session.act(Action::Input(drag), AREA);
    let orbit = session.state.orbit();
    let orbited = settle(&mut session, "the orbit", |job| job.orbit == orbit);
    assert_eq!(orbited.retina, 16, "an orbit keeps the full retina");
    assert_eq!(orbited.camera, full.camera);
    assert_eq!(session.status.cast, Some(cast), "and casts none");
    settle(&mut session, "the orbit in full", |job| {
        job.orbit == orbit && job.quality == Quality::Full
    });

    // The opacity and the depth cue only composite again, as an orbit does.
    session.act(Action::Input(Input::SetOpacity(0.004)), AREA);
    let seen = settle(&mut session, "the new opacity", |job| job.opacity == 0.004);
    assert_eq!(seen.retina, 16, "a new opacity keeps the full retina");
    session.act(Action::Input(Input::SetDepthCue(true)), AREA);
    let cued = settle(&mut session, "the depth cue", |job| {
        job.depth_cue && job.quality == Quality::Full
    });
    assert_eq!((cued.opacity, cued.orbit, cued.retina), (0.004, orbit, 16));
    assert_eq!(session.status.cast, Some(cast), "neither casts");
    session.act(Action::Input(Input::Reset), AREA);
    let reset = settle(&mut session, "the reset", |job| {
        !job.depth_cue && job.quality == Quality::Full
    });
    assert_eq!(reset.opacity, 0.1, "the scene's opacity again");

    session.act(Action::Input(Input::ToggleView), AREA);
    settle(&mut session, "the slice view", |job| {
        job.view == ViewMode::Slice
    });
}
