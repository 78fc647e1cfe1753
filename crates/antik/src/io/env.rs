//! What antik reads from the environment, in one place: the folder of the fit
//! cache and `ROS_PACKAGE_PATH`. The engine reads none of it; these decide what is
//! passed down.

use std::path::PathBuf;

/// The folder of fitted spheres: `ANTIK_CACHE_DIR` (empty: no cache), else
/// `$XDG_CACHE_HOME/antik`, else `$HOME/.cache/antik`; `spheres/` in it.
pub fn fit_cache_dir() -> Option<PathBuf> {
    match std::env::var_os("ANTIK_CACHE_DIR") {
        Some(d) if d.is_empty() => None,
        Some(d) => Some(PathBuf::from(d)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .filter(|d| !d.is_empty())
            .map(|d| PathBuf::from(d).join("antik"))
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/antik"))),
    }
    .map(|d| d.join("spheres"))
}

/// The folders of `ROS_PACKAGE_PATH` (empty ones skipped), where `package://`
/// mesh names are looked up after the packages given.
pub fn ros_package_path() -> Vec<PathBuf> {
    std::env::var_os("ROS_PACKAGE_PATH")
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}
