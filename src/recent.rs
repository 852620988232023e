//! Recently opened or saved scene files, most recent first, persisted
//! through eframe's storage (`App::save`) under [`RecentFiles::STORAGE_KEY`].

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A short most-recent-first list of scene paths without duplicates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RecentFiles {
    paths: Vec<PathBuf>,
}

impl RecentFiles {
    /// Key in eframe storage.
    pub const STORAGE_KEY: &'static str = "overshoot.recent_files";
    /// How many paths are kept.
    pub const MAX: usize = 8;

    /// Load from eframe storage (empty when absent or unreadable).
    pub fn load(storage: Option<&dyn eframe::Storage>) -> Self {
        storage
            .and_then(|s| eframe::get_value::<RecentFiles>(s, Self::STORAGE_KEY))
            .unwrap_or_default()
    }

    /// Write to eframe storage.
    pub fn store(&self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, Self::STORAGE_KEY, self);
    }

    /// Put `path` first (absolute when it can be made so).
    pub fn push(&mut self, path: &Path) {
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        self.paths.retain(|p| p != &path);
        self.paths.insert(0, path);
        self.paths.truncate(Self::MAX);
    }

    /// Forget `path` (e.g. after it failed to open).
    pub fn remove(&mut self, path: &Path) {
        self.paths.retain(|p| p != path);
    }

    pub fn clear(&mut self) {
        self.paths.clear();
    }

    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }

    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[derive(Default)]
    struct MemoryStorage(HashMap<String, String>);

    impl eframe::Storage for MemoryStorage {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.to_string(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }

    #[test]
    fn most_recent_first_without_duplicates_and_persisted() {
        let mut recent = RecentFiles::default();
        for i in 0..10 {
            recent.push(Path::new(&format!("/tmp/s{i}.toml")));
        }
        recent.push(Path::new("/tmp/s5.toml"));
        assert_eq!(recent.paths().len(), RecentFiles::MAX);
        assert_eq!(recent.paths()[0], Path::new("/tmp/s5.toml"));
        assert_eq!(
            recent
                .paths()
                .iter()
                .filter(|p| p.ends_with("s5.toml"))
                .count(),
            1
        );
        let mut storage = MemoryStorage::default();
        recent.store(&mut storage);
        assert_eq!(RecentFiles::load(Some(&storage)), recent);
        assert!(RecentFiles::load(None).is_empty());
    }
}
