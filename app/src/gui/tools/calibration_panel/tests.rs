//! The calibration panel's behaviour: overlays, sources, the fit and its files.

use super::*;

#[test]
fn changing_an_angle_moves_the_overlay() {
    let mut p = CalibrationPanel::default();
    let before = p.overlay().unwrap();
    assert!(before.grid.len() > 20 && !before.points.is_empty(), "{} grid lines", before.grid.len());
    p.params.bottom.calibration.pitch += 1f64.to_radians();
    let after = p.overlay().unwrap();
    assert_eq!(before.points, after.points, "the detections are the robot's, not the model's");
    // Looking 1° further down puts the same ground lines higher in the image.
    let mean_v = |o: &Overlay| o.grid.iter().map(|[a, b]| a.v + b.v).sum::<f64>() / o.grid.len() as f64;
    assert!(mean_v(&after) < mean_v(&before) - 5.0, "{} vs {}", mean_v(&after), mean_v(&before));
    p.layers = OverlayLayers { grid: false, field_lines: false, points: false };
    assert_eq!(p.overlay().unwrap(), Overlay::default());
}

#[test]
fn with_the_true_offsets_the_field_lines_lie_on_the_rendered_lines() {
    let mut p = CalibrationPanel { sim_scene: SimScene::Field, ..Default::default() };
    let line = touchline_sim::sensors::camera_render::RenderColours::builtin().line;
    let mut checked = 0;
    for camera in CameraId::ALL {
        p.select_camera(camera);
        let robot = p.sim.as_ref().unwrap();
        let img = robot.frame(&p.model, camera, 1, SimScene::Field, &p.league, p.field_pose).unwrap();
        p.params.camera_mut(camera).calibration = robot.hidden(camera);
        p.frame = 1;
        let o = p.overlay().unwrap();
        assert!(!o.field_lines.is_empty(), "{camera:?} sees a field line");
        assert!(o.points.is_empty(), "no corners detected on the field");
        for [a, b] in &o.field_lines {
            for t in [0.25, 0.5, 0.75] {
                let (u, v) = (a.u + t * (b.u - a.u), a.v + t * (b.v - a.v));
                let (u, v) = (u.clamp(0.0, 639.0) as u32, v.clamp(0.0, 479.0) as u32);
                assert_eq!(img.pixel(u, v), Some(line), "{camera:?} at ({u}, {v})");
                checked += 1;
            }
        }
    }
    assert!(checked >= 6, "{checked}");
    // Before the chessboard, no field lines are drawn.
    p.sim_scene = SimScene::Chessboard;
    assert!(p.overlay().unwrap().field_lines.is_empty());
}

#[test]
fn file_mode_uses_the_edited_head_and_live_mode_the_agents() {
    let mut p = CalibrationPanel { frame: 2, ..Default::default() };
    let robot = p.simulated_robot().unwrap();
    let neck = robot.neck(CameraId::Bottom, 2).unwrap();
    assert_eq!([p.head_geometry().neck_yaw, p.head_geometry().neck_pitch], neck);
    p.select_source(FrameSourceKind::ImageFiles);
    p.geometry[1].neck_yaw = 0.3;
    p.geometry[1].head_height += 0.05;
    let pose = p.camera_pose().unwrap();
    assert!((pose.yaw - 0.3).abs() < 1e-9, "{pose:?}");
    p.geometry[1].head_height = -1.0;
    assert!(p.overlay().is_err());
}

#[test]
fn auto_calibration_finds_the_hidden_offsets_and_save_round_trips() {
    let mut p = CalibrationPanel::default();
    for camera in CameraId::ALL {
        p.select_camera(camera);
        p.auto_calibrate();
        assert!(matches!(&p.status, Some((true, _))), "{:?}", p.status);
        let hidden = p.simulated_robot().unwrap().hidden(camera);
        let got = p.params.camera(camera).calibration;
        for (a, b) in [(got.roll, hidden.roll), (got.pitch, hidden.pitch), (got.yaw, hidden.yaw)] {
            assert!((a - b).abs().to_degrees() < 0.2, "{camera:?}: {got:?} vs {hidden:?}");
        }
    }
    let dir = std::env::temp_dir().join(format!("touchline-calpanel-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    p.save_path = dir.join("camera_robot1.toml").display().to_string();
    p.save();
    assert!(matches!(&p.status, Some((true, _))), "{:?}", p.status);
    let text = std::fs::read_to_string(&p.save_path).unwrap();
    assert_eq!(CameraParams::from_toml(&text, "saved").unwrap(), p.params);
    let saved = p.params.clone();
    p.params = CameraParams::builtin();
    p.load();
    assert_eq!(p.params, saved);
    // A bad value is not saved over the good file.
    p.params.top.intrinsics.focal_length = -1.0;
    p.save();
    assert!(matches!(&p.status, Some((false, m)) if m.contains("focal_length")), "{:?}", p.status);
    assert_eq!(std::fs::read_to_string(&p.save_path).unwrap(), text);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn without_detections_auto_calibration_says_why() {
    let mut p = CalibrationPanel::default();
    p.select_source(FrameSourceKind::ImageFiles);
    let before = p.params.clone();
    p.auto_calibrate();
    assert!(matches!(&p.status, Some((false, m)) if m.contains("no detected points")), "{:?}", p.status);
    assert_eq!(p.params, before);
}

#[test]
fn playing_steps_through_the_frames_and_wraps() {
    let mut p = CalibrationPanel::default();
    let n = p.frame_count();
    assert!(n > 1);
    p.advance(10.0);
    assert_eq!(p.frame, 0, "paused");
    p.playing = true;
    p.advance(p.settings.frame_period * (n as f64 + 1.5));
    assert_eq!(p.frame, 1);
}

#[test]
fn bad_panel_files_are_refused() {
    let text = include_str!("../../../../../assets/robot/calibration_panel.toml");
    let e = CalibrationPanelParams::from_toml(&text.replace("arc_segments = 48", "arc_segments = 0"), "p.toml")
        .unwrap_err();
    assert!(e.message.contains("arc_segments"), "{e}");
    let e = CalibrationPanelParams::from_toml(&format!("{text}\nspeed = 1\n"), "p.toml").unwrap_err();
    assert!(e.to_string().starts_with("p.toml:"), "{e}");
}

#[test]
fn a_dropped_path_opens_as_images_or_as_a_log() {
    let dir = std::env::temp_dir().join(format!("touchline-calpanel-drop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    image::RgbImage::from_pixel(4, 3, image::Rgb([90, 90, 90])).save(dir.join("frame.png")).unwrap();
    let mut p = CalibrationPanel::default();
    p.open_path(&dir);
    assert_eq!((p.source, p.frame_count()), (FrameSourceKind::ImageFiles, 1));
    p.open_path(&dir.join("frame.png"));
    assert_eq!((p.source, p.frame_count()), (FrameSourceKind::ImageFiles, 1));
    assert_eq!(p.to_remember.len(), 2, "both are remembered for the recent files");
    p.open_path(&dir.join("missing.MCAP"));
    assert_eq!(p.source, FrameSourceKind::Log);
    assert!(p.frame_error.is_some(), "a missing log says why");
    std::fs::remove_dir_all(&dir).unwrap();
}
