//! Mesh file names of a URDF to paths: `package://NAME/...` through the
//! packages given (`--package NAME=DIR`) and then `ROS_PACKAGE_PATH`,
//! `file://` URIs, absolute paths, and relative paths against the URDF's
//! folder.

use std::path::{Path, PathBuf};

/// Where package names and relative paths lead.
#[derive(Clone, Debug, Default)]
pub struct Resolver {
    /// The URDF's folder (relative paths start here).
    pub base: PathBuf,
    /// Packages named on the command line, first match wins.
    pub packages: Vec<(String, PathBuf)>,
    /// The folders of `ROS_PACKAGE_PATH`, searched for a folder `NAME`.
    pub search_path: Vec<PathBuf>,
}

/// Why a file name could not be turned into a path.
#[derive(Clone, Debug, PartialEq)]
pub enum Unresolved {
    /// `package://NAME/...` with a package found nowhere.
    UnknownPackage(String),
    /// A URI scheme other than `package://` and `file://`.
    Scheme(String),
}

impl Resolver {
    /// A resolver for a URDF at `urdf`, with `packages` and the folders of
    /// `ros_package_path` (colon-separated, as ROS writes it).
    pub fn new(
        urdf: &Path,
        packages: Vec<(String, PathBuf)>,
        ros_package_path: Option<&str>,
    ) -> Self {
        let base = urdf
            .parent()
            .map(Path::to_path_buf)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from("."));
        let search_path = ros_package_path
            .map(|s| {
                s.split(':')
                    .filter(|p| !p.is_empty())
                    .map(PathBuf::from)
                    .collect()
            })
            .unwrap_or_default();
        Resolver {
            base,
            packages,
            search_path,
        }
    }

    /// The path a URDF file name stands for (which may not exist).
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, Unresolved> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (name, tail) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some((_, dir)) = self.packages.iter().find(|(n, _)| n == name) {
                return Ok(dir.join(tail));
            }
            for dir in &self.search_path {
                let candidate = dir.join(name);
                if candidate.is_dir() {
                    return Ok(candidate.join(tail));
                }
                // A folder on the path may be the package itself.
                if dir.file_name().is_some_and(|f| f == name) && dir.is_dir() {
                    return Ok(dir.join(tail));
                }
            }
            return Err(Unresolved::UnknownPackage(name.to_string()));
        }
        if let Some(rest) = filename.strip_prefix("file://") {
            return Ok(PathBuf::from(rest));
        }
        if let Some((scheme, _)) = filename.split_once("://") {
            return Err(Unresolved::Scheme(scheme.to_string()));
        }
        let p = Path::new(filename);
        Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base.join(p)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_file_and_relative() {
        let r = Resolver::new(
            Path::new("/a/b/robot.urdf"),
            vec![("pkg".into(), PathBuf::from("/p"))],
            None,
        );
        assert_eq!(
            r.resolve("package://pkg/m/x.stl"),
            Ok(PathBuf::from("/p/m/x.stl"))
        );
        assert_eq!(
            r.resolve("package://nope/x.stl"),
            Err(Unresolved::UnknownPackage("nope".into()))
        );
        assert_eq!(r.resolve("file:///m/x.stl"), Ok(PathBuf::from("/m/x.stl")));
        assert_eq!(
            r.resolve("meshes/x.stl"),
            Ok(PathBuf::from("/a/b/meshes/x.stl"))
        );
        assert!(matches!(
            r.resolve("http://h/x.stl"),
            Err(Unresolved::Scheme(_))
        ));
    }

    #[test]
    fn ros_package_path_after_the_given_packages() {
        let root = std::env::temp_dir().join(format!("ballcover-resolve-{}", std::process::id()));
        std::fs::create_dir_all(root.join("ws/src/arm_description")).unwrap();
        let search = format!("/nonexistent:{}", root.join("ws/src").display());
        let r = Resolver::new(Path::new("robot.urdf"), Vec::new(), Some(&search));
        assert_eq!(r.base, PathBuf::from("."));
        assert_eq!(
            r.resolve("package://arm_description/meshes/a.stl"),
            Ok(root.join("ws/src/arm_description/meshes/a.stl"))
        );
        // A folder on the path that is the package itself.
        let own = root.join("ws/src/arm_description").display().to_string();
        let r = Resolver::new(Path::new("robot.urdf"), Vec::new(), Some(&own));
        assert_eq!(
            r.resolve("package://arm_description/a.stl"),
            Ok(root.join("ws/src/arm_description/a.stl"))
        );
        // --package wins over the path.
        let r = Resolver::new(
            Path::new("robot.urdf"),
            vec![("arm_description".into(), PathBuf::from("/given"))],
            Some(&search),
        );
        assert_eq!(
            r.resolve("package://arm_description/a.stl"),
            Ok(PathBuf::from("/given/a.stl"))
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}
