//! The recent files of each purpose ("kind"): kept in egui's context data,
//! so any panel reads or adds to them without plumbing, and saved by the
//! window with its settings.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How many paths each kind keeps.
pub const RECENT_CAP: usize = 10;
/// Where in the context's data the list lives.
const RECENT_FILES_ID: &str = "touchline_recent_files";

/// Per kind, its paths, the most recent first, absolute, without repeats.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RecentFiles {
    kinds: BTreeMap<String, Vec<PathBuf>>,
}

impl RecentFiles {
    fn id() -> egui::Id {
        egui::Id::unique(RECENT_FILES_ID)
    }

    /// The context's list; empty until someone set or added to it.
    pub fn get(ctx: &egui::Context) -> Self {
        ctx.data(|d| d.get_temp::<Self>(Self::id())).unwrap_or_default()
    }

    /// Replaces the context's list, as the window does with its saved one.
    pub fn set(ctx: &egui::Context, recent: Self) {
        ctx.data_mut(|d| d.insert_temp(Self::id(), recent));
    }

    /// Puts `path` first in `kind`'s list of the context.
    pub fn remember(ctx: &egui::Context, kind: &str, path: &Path) {
        let mut recent = Self::get(ctx);
        if recent.add(kind, path) {
            Self::set(ctx, recent);
        }
    }

    /// `kind`'s paths, the most recent first.
    pub fn paths(&self, kind: &str) -> &[PathBuf] {
        self.kinds.get(kind).map_or(&[], Vec::as_slice)
    }

    /// Puts `path` (made absolute) first in `kind`'s list, dropping an
    /// older copy and the oldest beyond [`RECENT_CAP`]; whether anything changed.
    /// A path that is not UTF-8 is not kept: the settings file could not hold it.
    pub fn add(&mut self, kind: &str, path: &Path) -> bool {
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        if path.to_str().is_none() || path.as_os_str().is_empty() {
            return false;
        }
        let list = self.kinds.entry(kind.to_string()).or_default();
        if list.first() == Some(&path) {
            return false;
        }
        list.retain(|p| p != &path);
        list.insert(0, path);
        list.truncate(RECENT_CAP);
        true
    }

    /// Forgets `path` in `kind`'s list.
    pub fn remove(&mut self, kind: &str, path: &Path) {
        if let Some(list) = self.kinds.get_mut(kind) {
            list.retain(|p| p != path);
            if list.is_empty() {
                self.kinds.remove(kind);
            }
        }
    }

    /// Forgets every path of `kind`.
    pub fn clear(&mut self, kind: &str) {
        self.kinds.remove(kind);
    }

    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }
}
