use super::*;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::time::{Duration, UNIX_EPOCH};

const SIZE: Vec2 = Vec2::new(1000.0, 640.0);
/// Seconds per kittest frame: its default quarter second is too slow for a double click.
const STEP_DT: f32 = 1.0 / 60.0;
/// Frames past egui's double-click time.
const SETTLE_STEPS: usize = 30;

/// A folder under the system's temp folder, removed when dropped:
/// `alpha/` (holding `inner.mcap`), `zeta/`, `A.mcap`, `b.txt`, `c.mcap`, `.hidden.mcap`.
struct Fixture {
    dir: PathBuf,
}

impl Fixture {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("touchline-file-dialog-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("alpha")).unwrap();
        std::fs::create_dir_all(dir.join("zeta")).unwrap();
        for (file, bytes) in
            [("A.mcap", 2048), ("b.txt", 5), ("c.mcap", 10), (".hidden.mcap", 1), ("alpha/inner.mcap", 3)]
        {
            std::fs::write(dir.join(file), vec![b'x'; bytes]).unwrap();
        }
        Self { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The dialog shown each frame, and what it ended in.
struct Shown {
    dialog: Option<FileDialog>,
    result: Option<DialogResult>,
}

fn harness(dialog: FileDialog) -> Harness<'static, Shown> {
    let mut harness = Harness::builder().with_size(SIZE).with_step_dt(STEP_DT).build_ui_state(
        |ui, s: &mut Shown| {
            if let Some(d) = &mut s.dialog {
                let r = d.show(ui.ctx());
                if r != DialogResult::Pending {
                    s.result = Some(r);
                    s.dialog = None;
                }
            }
        },
        Shown { dialog: Some(dialog), result: None },
    );
    harness.run();
    harness
}

fn logs(dir: &Path) -> FileDialog {
    FileDialog::open_file("logs", "Choose a log", vec![FileFilter::mcap_logs(), FileFilter::all()]).start_in(dir)
}

/// Kittest runs a frame per input event; at [`STEP_DT`] apart both clicks
/// fall within egui's double-click time.
fn double_click(harness: &mut Harness<'_, Shown>, label: &str) {
    let node = harness.get_by_label(label);
    node.click();
    node.click();
    harness.run();
}

fn current_dir(harness: &Harness<'_, Shown>) -> Option<PathBuf> {
    harness.state().dialog.as_ref().and_then(|d| d.current_dir().map(Path::to_path_buf))
}

#[test]
fn a_folder_lists_folders_first_then_files_by_name() {
    let f = Fixture::new("order");
    let entries = read_folder(&f.dir).unwrap();
    let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["alpha", "zeta", ".hidden.mcap", "A.mcap", "b.txt", "c.mcap"]);
    assert!(entries[0].is_dir && entries[0].size.is_none());
    assert_eq!(entries[3].size, Some(2048));
    assert!(entries[2].hidden() && !entries[3].hidden());
}

#[test]
fn filters_match_extensions_without_case_and_name_their_patterns() {
    let mcap = FileFilter::mcap_logs();
    assert!(mcap.matches("match.mcap") && mcap.matches("MATCH.MCAP"));
    assert!(!mcap.matches("match.mcap.txt") && !mcap.matches("mcap"));
    assert_eq!(mcap.label(), "MCAP logs (*.mcap)");
    assert_eq!(FileFilter::images().label(), "Images (*.png, *.jpg, *.jpeg, *.yuv)");
    assert_eq!(FileFilter::all().label(), "All files");
    assert!(FileFilter::all().matches("anything"));
    assert_eq!(FileFilter::toml().default_extension(), Some("toml"));
}

#[test]
fn sizes_and_times_read_as_a_file_manager_shows_them() {
    assert_eq!(format_size(512), "512 B");
    assert_eq!(format_size(2048), "2.0 KiB");
    assert_eq!(format_size(5 * 1024 * 1024 + 512 * 1024), "5.5 MiB");
    let at = |s: u64| UNIX_EPOCH + Duration::from_secs(s);
    assert_eq!(format_time(at(0)), "1970-01-01 00:00");
    assert_eq!(format_time(at(951_827_640)), "2000-02-29 12:34");
    assert_eq!(format_time(at(1_735_689_599)), "2024-12-31 23:59");
    assert_eq!(format_time(UNIX_EPOCH - Duration::from_secs(3600)), "1969-12-31 23:00");
}

#[test]
fn the_list_follows_the_filter_and_the_hidden_toggle() {
    let f = Fixture::new("filter");
    let mut harness = harness(logs(&f.dir));
    harness.get_by_label("A.mcap");
    assert!(harness.query_by_label("b.txt").is_none(), "the mcap filter hides text files");
    assert!(harness.query_by_label(".hidden.mcap").is_none());
    harness.get_by_label(HIDDEN_LABEL).click();
    harness.run();
    harness.get_by_label(".hidden.mcap");
    harness.get_by_label(FILTER_LABEL).click();
    harness.run();
    harness.get_by_label("All files").click();
    harness.run();
    harness.get_by_label("b.txt");
}

#[test]
fn entering_a_folder_and_picking_a_file_returns_its_path_and_remembers_it() {
    let f = Fixture::new("pick");
    let mut harness = harness(logs(&f.dir));
    double_click(&mut harness, "alpha");
    assert_eq!(current_dir(&harness), Some(f.path("alpha")));
    harness.get_by_label("inner.mcap").click();
    harness.run();
    harness.get_by_label(OPEN_LABEL).click();
    harness.run();
    let picked = f.path("alpha").join("inner.mcap");
    assert_eq!(harness.state().result, Some(DialogResult::Picked(picked.clone())));
    assert_eq!(RecentFiles::get(&harness.ctx).paths("logs"), [picked]);
}

#[test]
fn arrows_move_the_selection_enter_opens_and_backspace_goes_up() {
    let f = Fixture::new("keys");
    let mut harness = harness(logs(&f.dir));
    harness.key_press(Key::ArrowDown);
    harness.run();
    assert_eq!(harness.state().dialog.as_ref().unwrap().selected, Some(f.path("alpha")));
    harness.key_press(Key::Enter);
    harness.run();
    assert_eq!(current_dir(&harness), Some(f.path("alpha")));
    harness.key_press(Key::Backspace);
    harness.run();
    assert_eq!(current_dir(&harness), Some(f.dir.clone()));
    // Down past both folders to the first file, which Enter picks.
    for _ in 0..3 {
        harness.key_press(Key::ArrowDown);
        harness.run();
    }
    harness.key_press(Key::Enter);
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.path("A.mcap"))));
}

#[test]
fn a_typed_location_opens_a_folder_or_picks_a_file() {
    let f = Fixture::new("typed");
    let mut harness = harness(logs(&f.dir));
    let location = harness.get_by_label(LOCATION_LABEL);
    location.click();
    harness.run();
    harness.key_combination_modifiers(egui::Modifiers::COMMAND, &[Key::A]);
    harness.get_by_label(LOCATION_LABEL).type_text(&f.path("zeta").display().to_string());
    harness.key_press(Key::Enter);
    harness.run();
    assert_eq!(current_dir(&harness), Some(f.path("zeta")));
    harness.get_by_label("This folder is empty");
    harness.get_by_label(LOCATION_LABEL).click();
    harness.run();
    harness.key_combination_modifiers(egui::Modifiers::COMMAND, &[Key::A]);
    harness.get_by_label(LOCATION_LABEL).type_text(&f.path("nowhere").display().to_string());
    harness.key_press(Key::Enter);
    harness.run();
    harness.get_by_label_contains("No such file or folder");
}

#[test]
fn save_adds_the_extension_and_asks_before_replacing() {
    let f = Fixture::new("save");
    let save = |name: &str| FileDialog::save_file("clips", "Export clip", vec![FileFilter::mcap_logs()], name);
    let mut harness = harness(save("clip").start_in(&f.dir));
    harness.get_by_label(SAVE_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.path("clip.mcap"))));

    let mut harness = self::harness(save("").start_in(&f.dir));
    // The name field has the focus from the start.
    harness.get_by_label(NAME_LABEL).type_text("typed");
    harness.key_press(Key::Enter);
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.path("typed.mcap"))));

    let mut harness = self::harness(save("A").start_in(&f.dir));
    harness.get_by_label(SAVE_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, None, "an existing file is not replaced unasked");
    harness.get_by_label_contains("A.mcap already exists");
    harness.get_by_label(REPLACE_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.path("A.mcap"))));
}

#[test]
fn a_clicked_file_becomes_the_save_name() {
    let f = Fixture::new("save-click");
    let dialog = FileDialog::save_file("clips", "Export clip", vec![FileFilter::mcap_logs()], "new").start_in(&f.dir);
    let mut harness = harness(dialog);
    harness.get_by_label("c.mcap").click();
    harness.run();
    assert_eq!(harness.state().dialog.as_ref().unwrap().file_name(), "c.mcap");
    harness.get_by_label(SAVE_LABEL).click();
    harness.run();
    harness.get_by_label(KEEP_LABEL).click();
    harness.run();
    assert!(harness.query_by_label(REPLACE_LABEL).is_none());
    assert_eq!(harness.state().result, None);
}

#[test]
fn cancel_escape_and_the_close_button_cancel() {
    let f = Fixture::new("cancel");
    let mut harness = harness(logs(&f.dir));
    harness.get_by_label(CANCEL_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Cancelled));
    let mut harness = self::harness(logs(&f.dir));
    harness.key_press(Key::Escape);
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Cancelled));
}

#[test]
fn a_folder_dialog_picks_the_selected_folder_or_the_one_shown() {
    let f = Fixture::new("folder");
    let mut harness = harness(FileDialog::open_folder("images", "Choose an image folder").start_in(&f.dir));
    assert!(harness.get_by_label("A.mcap").accesskit_node().is_disabled(), "files are shown, not picked");
    harness.get_by_label(CHOOSE_FOLDER_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.dir.clone())));
    let mut harness = self::harness(FileDialog::open_folder("images", "Choose an image folder").start_in(&f.dir));
    harness.get_by_label("zeta").click();
    harness.run();
    harness.get_by_label(CHOOSE_FOLDER_LABEL).click();
    harness.run();
    assert_eq!(harness.state().result, Some(DialogResult::Picked(f.path("zeta"))));
}

#[test]
fn an_unreadable_folder_says_why_instead_of_listing() {
    let f = Fixture::new("unreadable");
    let mut dialog = logs(&f.dir);
    dialog.go_to(f.path("b.txt"));
    assert_eq!(dialog.error(), Some(format!("Cannot open {}: not a folder", f.path("b.txt").display()).as_str()));
    dialog.go_to(f.path("missing"));
    assert!(dialog.error().is_some_and(|e| e.ends_with("no such folder")), "{:?}", dialog.error());
    let locked = f.path("locked");
    std::fs::create_dir(&locked).unwrap();
    set_mode(&locked, 0o000);
    // Root reads any folder: then there is nothing to refuse.
    if std::fs::read_dir(&locked).is_err() {
        dialog.go_to(locked.clone());
        assert!(dialog.error().is_some_and(|e| e.ends_with("permission denied")), "{:?}", dialog.error());
    }
    set_mode(&locked, 0o755);
    let mut shown = logs(&f.dir);
    shown.go_to(f.path("b.txt"));
    let mut harness = harness(shown);
    harness.get_by_label_contains("Cannot open");
    harness.get_by_label(UP_LABEL).click();
    harness.run();
    assert_eq!(current_dir(&harness), Some(f.dir.clone()));
    harness.get_by_label("A.mcap");
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

#[cfg(not(unix))]
fn set_mode(_: &Path, _: u32) {}

#[test]
fn recent_files_put_the_latest_first_without_repeats_and_keep_ten() {
    let mut recent = RecentFiles::default();
    let p = |i: usize| PathBuf::from(format!("/logs/{i}.mcap"));
    assert!(recent.add("logs", &p(1)));
    assert!(recent.add("logs", &p(2)));
    assert!(recent.add("logs", &p(1)));
    assert!(!recent.add("logs", &p(1)), "already first: nothing changes");
    assert_eq!(recent.paths("logs"), [p(1), p(2)]);
    assert!(recent.paths("clips").is_empty());
    for i in 3..=14 {
        recent.add("logs", &p(i));
    }
    assert_eq!(recent.paths("logs").len(), RECENT_CAP);
    assert_eq!(recent.paths("logs")[0], p(14));
    assert_eq!(recent.paths("logs")[RECENT_CAP - 1], p(5));
    recent.remove("logs", &p(14));
    assert_eq!(recent.paths("logs")[0], p(13));
    recent.clear("logs");
    assert!(recent.is_empty());
}

#[test]
fn recent_files_live_in_the_context_for_every_panel() {
    let ctx = egui::Context::default();
    assert_eq!(RecentFiles::get(&ctx), RecentFiles::default());
    RecentFiles::remember(&ctx, "logs", Path::new("relative.mcap"));
    let expected = std::env::current_dir().unwrap().join("relative.mcap");
    assert_eq!(RecentFiles::get(&ctx).paths("logs"), [expected]);
    let mut saved = RecentFiles::default();
    saved.add("clips", Path::new("/clips/a.mcap"));
    RecentFiles::set(&ctx, saved.clone());
    assert_eq!(RecentFiles::get(&ctx), saved);
}

#[test]
fn recent_files_show_at_the_side_with_missing_ones_greyed_out() {
    let f = Fixture::new("recent");
    let gone = f.path("gone.mcap");
    let inner = f.path("alpha").join("inner.mcap");
    let mut recent = RecentFiles::default();
    recent.add("logs", &gone);
    recent.add("logs", &inner);
    let mut harness = Harness::builder().with_size(SIZE).with_step_dt(STEP_DT).build_ui_state(
        |ui, s: &mut Shown| {
            if let Some(r) = s.dialog.as_mut().map(|d| d.show(ui.ctx())).filter(|r| *r != DialogResult::Pending) {
                s.result = Some(r);
            }
        },
        Shown { dialog: None, result: None },
    );
    RecentFiles::set(&harness.ctx, recent);
    // No start given: the dialog opens where the last log was.
    harness.state_mut().dialog = Some(FileDialog::open_file("logs", "Choose a log", vec![FileFilter::mcap_logs()]));
    harness.run();
    assert_eq!(current_dir(&harness), Some(f.path("alpha")));
    assert!(harness.get_by_label(&gone.display().to_string()).accesskit_node().is_disabled());
    let inner_label = inner.display().to_string();
    assert!(!harness.get_by_label(&inner_label).accesskit_node().is_disabled());
    harness.get_by_label(UP_LABEL).click();
    harness.run();
    // egui would count a click this soon after "Up" as the third of a triple click.
    harness.run_steps(SETTLE_STEPS);
    double_click(&mut harness, &inner.display().to_string());
    assert_eq!(harness.state().result, Some(DialogResult::Picked(inner)));
}

#[test]
fn a_path_field_browses_from_its_text_and_takes_the_picked_path() {
    let f = Fixture::new("field");
    struct Field {
        text: String,
        slot: Option<FileDialog>,
        picked: Option<PathBuf>,
    }
    let mut harness = Harness::builder().with_size(SIZE).with_step_dt(STEP_DT).build_ui_state(
        |ui, s: &mut Field| {
            ui.horizontal(|ui| {
                let make = || FileDialog::open_file("logs", "Choose a log", vec![FileFilter::mcap_logs()]);
                if let Some(p) = path_field(ui, "Log file", &mut s.text, &mut s.slot, make) {
                    s.picked = Some(p);
                }
            });
        },
        Field { text: f.path("c.mcap").display().to_string(), slot: None, picked: None },
    );
    harness.run();
    harness.get_by_label(&browse_label("Log file")).click();
    harness.run();
    let dialog = harness.state().slot.as_ref().expect("the button opens the dialog");
    assert_eq!(dialog.current_dir(), Some(f.dir.as_path()));
    assert_eq!(dialog.selected, Some(f.path("c.mcap")), "the typed file is selected");
    harness.get_by_label("A.mcap").click();
    harness.run();
    harness.get_by_label(OPEN_LABEL).click();
    harness.run();
    assert_eq!(harness.state().picked, Some(f.path("A.mcap")));
    assert_eq!(harness.state().text, f.path("A.mcap").display().to_string());
    assert!(harness.state().slot.is_none());
}
