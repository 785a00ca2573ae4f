//! What the file dialog shows of a folder: its entries, read once per visit
//! and sorted folders first, the extension filters, and the size and date
//! texts of the list's columns. No egui here, so it is tested on its own.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

const SECONDS_PER_DAY: i64 = 86_400;
const SECONDS_PER_HOUR: i64 = 3_600;
const SECONDS_PER_MINUTE: i64 = 60;
/// Binary units, as file managers show sizes.
const SIZE_UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
const SIZE_STEP: f64 = 1024.0;

/// One extension filter of the dialog's "File type" list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileFilter {
    pub name: String,
    /// Lower-case, without the dot; empty for every file.
    pub extensions: Vec<String>,
}

impl FileFilter {
    pub fn new(name: impl Into<String>, extensions: &[&str]) -> Self {
        let extensions = extensions.iter().map(|e| e.trim_start_matches('.').to_ascii_lowercase()).collect();
        Self { name: name.into(), extensions }
    }

    /// Every file, whatever its name.
    pub fn all() -> Self {
        Self::new("All files", &[])
    }

    pub fn mcap_logs() -> Self {
        Self::new("MCAP logs", &["mcap"])
    }

    pub fn images() -> Self {
        Self::new("Images", &["png", "jpg", "jpeg", "yuv"])
    }

    pub fn png_images() -> Self {
        Self::new("PNG images", &["png"])
    }

    pub fn toml() -> Self {
        Self::new("TOML", &["toml"])
    }

    /// "MCAP logs (*.mcap)", as the list shows it.
    pub fn label(&self) -> String {
        if self.extensions.is_empty() {
            return self.name.clone();
        }
        let patterns: Vec<String> = self.extensions.iter().map(|e| format!("*.{e}")).collect();
        format!("{} ({})", self.name, patterns.join(", "))
    }

    /// Whether a file of this name passes, its extension compared without case.
    pub fn matches(&self, name: &str) -> bool {
        if self.extensions.is_empty() {
            return true;
        }
        let Some(ext) = Path::new(name).extension().and_then(|e| e.to_str()) else { return false };
        self.extensions.iter().any(|e| e.eq_ignore_ascii_case(ext))
    }

    /// The extension a saved name without one gets.
    pub fn default_extension(&self) -> Option<&str> {
        self.extensions.first().map(String::as_str)
    }
}

/// One entry of a folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub name: String,
    pub path: PathBuf,
    /// A folder, or a link to one.
    pub is_dir: bool,
    /// Bytes; `None` for folders and entries whose metadata cannot be read.
    pub size: Option<u64>,
    pub modified: Option<SystemTime>,
}

impl Entry {
    /// Hidden the Unix way: the name starts with a dot.
    pub fn hidden(&self) -> bool {
        self.name.starts_with('.')
    }
}

/// The entries of `dir`, folders first, each group by name without case;
/// a readable reason when the folder cannot be listed.
pub fn read_folder(dir: &Path) -> Result<Vec<Entry>, String> {
    let read = std::fs::read_dir(dir).map_err(|e| folder_error(dir, &e))?;
    let mut entries: Vec<Entry> = read
        .filter_map(Result::ok)
        .map(|e| {
            let path = e.path();
            // Follow links, so a link to a folder opens like one; a broken link stays a file.
            let meta = std::fs::metadata(&path).or_else(|_| e.metadata()).ok();
            let is_dir = meta.as_ref().is_some_and(std::fs::Metadata::is_dir);
            Entry {
                name: e.file_name().to_string_lossy().into_owned(),
                size: meta.as_ref().filter(|_| !is_dir).map(std::fs::Metadata::len),
                modified: meta.as_ref().and_then(|m| m.modified().ok()),
                path,
                is_dir,
            }
        })
        .collect();
    entries.sort_by(|a, b| {
        b.is_dir
            .cmp(&a.is_dir)
            .then_with(|| a.name.to_lowercase().cmp(&b.name.to_lowercase()))
            .then(a.name.cmp(&b.name))
    });
    Ok(entries)
}

/// "Cannot open /root: permission denied", from an I/O error.
pub fn folder_error(dir: &Path, e: &std::io::Error) -> String {
    use std::io::ErrorKind;
    let why = match e.kind() {
        ErrorKind::PermissionDenied => "permission denied".to_string(),
        ErrorKind::NotFound => "no such folder".to_string(),
        ErrorKind::NotADirectory => "not a folder".to_string(),
        _ => e.to_string(),
    };
    format!("Cannot open {}: {why}", dir.display())
}

/// "4.2 MiB": one decimal above a KiB.
pub fn format_size(bytes: u64) -> String {
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= SIZE_STEP && unit + 1 < SIZE_UNITS.len() {
        value /= SIZE_STEP;
        unit += 1;
    }
    if unit == 0 { format!("{bytes} B") } else { format!("{value:.1} {}", SIZE_UNITS[unit]) }
}

/// "2025-03-01 14:05", in UTC: the dialog has no time-zone data.
pub fn format_time(t: SystemTime) -> String {
    let secs = match t.duration_since(UNIX_EPOCH) {
        Ok(d) => i64::try_from(d.as_secs()).unwrap_or(i64::MAX),
        Err(e) => -i64::try_from(e.duration().as_secs()).unwrap_or(i64::MAX),
    };
    let (year, month, day) = civil_date(secs.div_euclid(SECONDS_PER_DAY));
    let of_day = secs.rem_euclid(SECONDS_PER_DAY);
    let (hour, minute) = (of_day / SECONDS_PER_HOUR, of_day % SECONDS_PER_HOUR / SECONDS_PER_MINUTE);
    format!("{year:04}-{month:02}-{day:02} {hour:02}:{minute:02}")
}

/// The proleptic Gregorian date `days` after 1970-01-01, counted in
/// 400-year eras of 146 097 days that start on 1 March (so the leap day
/// ends a year).
fn civil_date(days: i64) -> (i64, u32, u32) {
    const DAYS_PER_ERA: i64 = 146_097;
    /// 1970-01-01 is this many days after 0000-03-01.
    const EPOCH_SHIFT: i64 = 719_468;
    /// The last day of an era's first 4, 100 and 400 years, where the leap rules step.
    const LAST_OF_4: i64 = 1_460;
    const LAST_OF_100: i64 = 36_524;
    const LAST_OF_400: i64 = DAYS_PER_ERA - 1;
    const DAYS_PER_YEAR: i64 = 365;
    let z = days + EPOCH_SHIFT;
    let era = z.div_euclid(DAYS_PER_ERA);
    let day_of_era = z.rem_euclid(DAYS_PER_ERA);
    let year_of_era =
        (day_of_era - day_of_era / LAST_OF_4 + day_of_era / LAST_OF_100 - day_of_era / LAST_OF_400) / DAYS_PER_YEAR;
    let day_of_year = day_of_era - (DAYS_PER_YEAR * year_of_era + year_of_era / 4 - year_of_era / 100);
    // Months from March, 153 days in each five.
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = (day_of_year - (153 * month_from_march + 2) / 5 + 1) as u32;
    let month = if month_from_march < 10 { month_from_march + 3 } else { month_from_march - 9 } as u32;
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// The user's home folder, from the environment.
pub fn home_dir() -> Option<PathBuf> {
    ["HOME", "USERPROFILE"].iter().find_map(std::env::var_os).filter(|h| !h.is_empty()).map(PathBuf::from)
}

/// `~` and `~/…` as the home folder; anything else as it is.
pub fn expand_home(typed: &str) -> PathBuf {
    match (typed.strip_prefix('~'), home_dir()) {
        (Some(rest), Some(home)) if rest.is_empty() || rest.starts_with(['/', '\\']) => {
            home.join(rest.trim_start_matches(['/', '\\']))
        }
        _ => PathBuf::from(typed),
    }
}
