//! All settings and tolerances, in one place, with documented defaults and
//! a [`Settings::validate`].

/// Why a setting is invalid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SettingsError {
    /// A limit is zero.
    #[error("setting `{name}` must be at least 1, got {value}")]
    ZeroLimit {
        /// Name of the setting.
        name: &'static str,
        /// The value given.
        value: u64,
    },
    /// A tolerance is negative, NaN or infinite.
    #[error("tolerance `{name}` must be a finite number >= 0, got {value}")]
    BadTolerance {
        /// Name of the tolerance.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Limits on input size, checked before anything large is allocated.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    /// Largest accepted number of vertex records in a file. Default 20 million.
    pub max_vertices: u64,
    /// Largest accepted number of face records in a file. Default 40 million.
    pub max_faces: u64,
    /// Largest accepted input file, in bytes. Default 4 GiB.
    pub max_file_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_vertices: 20_000_000,
            max_faces: 40_000_000,
            max_file_bytes: 4 << 30,
        }
    }
}

/// Named numerical tolerances. Geometric *decisions* are exact (see
/// `geom::predicates`); these tolerances only classify measured quantities.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    /// A closed surface whose |signed volume| is at most this fraction of
    /// the cube of its longest bounding-box edge is reported as enclosing
    /// zero volume. Default `1e-12` (a closed surface folded flat, in
    /// f64 arithmetic, lands many orders of magnitude below any real solid).
    pub zero_volume_relative: f64,
    /// Vertices whose coordinates all agree within this fraction of the
    /// longest bounding-box edge are merged after reading (round-off noise
    /// in CAD exports, such as `0` next to `2.4e-18`). Default `1e-10`,
    /// far below the resolution of an f32 file (about `6e-8`); `0` merges
    /// only bit-identical positions. The number merged is reported.
    pub merge_relative: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            zero_volume_relative: 1e-12,
            merge_relative: 1e-10,
        }
    }
}

/// Every setting of the pipeline.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Input size limits.
    pub limits: Limits,
    /// Numerical tolerances.
    pub tolerances: Tolerances,
    /// Accept a mesh whose only defect is inward orientation (negative
    /// volume) by flipping every triangle. Default `false`: such a mesh is
    /// rejected unless the user asks for the fix.
    pub fix_orientation: bool,
}

impl Settings {
    /// Checks every setting; the pipeline calls this before it starts.
    ///
    /// ```
    /// let s = ballcover::Settings::default();
    /// assert!(s.validate().is_ok());
    /// ```
    pub fn validate(&self) -> Result<(), SettingsError> {
        let l = &self.limits;
        for (name, value) in [
            ("limits.max_vertices", l.max_vertices),
            ("limits.max_faces", l.max_faces),
            ("limits.max_file_bytes", l.max_file_bytes),
        ] {
            if value == 0 {
                return Err(SettingsError::ZeroLimit { name, value });
            }
        }
        let t = &self.tolerances;
        for (name, value) in [
            ("tolerances.zero_volume_relative", t.zero_volume_relative),
            ("tolerances.merge_relative", t.merge_relative),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SettingsError::BadTolerance { name, value });
            }
        }
        Ok(())
    }
}
