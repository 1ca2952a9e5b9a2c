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
    /// An offset that is not a positive finite number (or percentage).
    #[error("offset `{given}` must be a positive number, like `1%` (of the longest bounding-box edge) or `0.002` (mesh units)")]
    BadOffset {
        /// The text or value given.
        given: String,
    },
    /// A set-cover setting is invalid.
    #[error(transparent)]
    Cover(#[from] crate::cover::CoverSettingsError),
    /// A sphere count of zero.
    #[error("the sphere count must be at least 1")]
    BadCount,
    /// A `--count` search precision that is not a finite number > 0.
    #[error("setting `count_precision` must be a finite number > 0, got {0}")]
    BadCountPrecision(f64),
    /// A command-line count that is not a whole number >= 1.
    #[error("`{given}` must be a positive whole number (at least 1)")]
    BadCountText {
        /// The text given.
        given: String,
    },
    /// A duration that is not a finite number of seconds >= 0.
    #[error("`{given}` must be a positive number of seconds (or 0)")]
    BadSeconds {
        /// The text given.
        given: String,
    },
    /// A `--scale` that is not a finite number > 0.
    #[error(
        "the scale must be a finite number > 0 (0.001 turns millimetres into metres), got {0}"
    )]
    BadScale(f64),
    /// A `--spacing` that is not `auto`, `off` or a positive length.
    #[error("spacing `{given}` must be `auto`, `off`, or a positive length like `1%` (of the longest bounding-box edge) or `0.002` (mesh units)")]
    BadSpacing {
        /// The text or value given.
        given: String,
    },
    /// A HiGHS time limit in a build without HiGHS.
    #[error(
        "a HiGHS time limit (--highs-time-limit) needs HiGHS, and this build has none: {}",
        crate::cover::HIGHS_BUILD_HINT
    )]
    NoHighs,
    /// A [`RoundSettings`] field out of range.
    #[error("setting `rounds.{name}` must be {want}, got {value}")]
    BadRounds {
        /// The field.
        name: &'static str,
        /// The range it must be in.
        want: &'static str,
        /// The value given.
        value: f64,
    },
    /// A `--memory-limit` that is not `auto`, `off` or a size.
    #[error("memory limit `{given}` must be `auto`, `off`, or a size like `8G`, `500M` or `2000000000` (bytes)")]
    BadMemoryLimit {
        /// The text given.
        given: String,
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
    /// Most sample points a `--spacing` refinement may make (vertices plus
    /// added points). A finer spacing is refused up front with the spacing
    /// that would fit. Default 5 million.
    #[serde(default = "default_max_sample_points")]
    pub max_sample_points: u64,
    /// Most sample points [`Spacing::Auto`] adds to the vertices: beyond
    /// this its spacing grows (reported), because a larger spacing only adds
    /// balls of lone triangles, never a wrong cover. Default 30 000, where a
    /// surface cover of a robot link at 8 to 20 balls stays well under a
    /// second.
    #[serde(default = "default_auto_sample_points")]
    pub auto_sample_points: u64,
    /// The most memory a set cover may take (`--memory-limit`): before
    /// the incidence matrix is built its size is estimated
    /// ([`crate::pipeline::MemoryEstimate`]) and a job above the limit is
    /// refused with the offset that would fit. Default
    /// [`MemoryLimit::Auto`] (90% of the memory available then).
    #[serde(default)]
    pub memory_limit: MemoryLimit,
}

/// The most memory one set cover may take (`--memory-limit`), checked
/// against an estimate before its incidence matrix is built
/// ([`crate::pipeline::MemoryEstimate`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MemoryLimit {
    /// [`AUTO_MEMORY_FRACTION`] of the memory available when the check
    /// runs (`MemAvailable` of `/proc/meminfo`, else `MemTotal`); no limit
    /// where neither can be read.
    #[default]
    Auto,
    /// No limit.
    Off,
    /// This many bytes.
    Bytes(u64),
}

/// The share of the available memory that [`MemoryLimit::Auto`] allows:
/// most of it, with room left for the rest of the machine and for the
/// estimate's error (the estimates were 1.03 to 1.19 times the measured
/// peaks, see [`crate::pipeline::BYTES_PER_NONZERO`]).
pub const AUTO_MEMORY_FRACTION: f64 = 0.9;

impl MemoryLimit {
    /// The limit in bytes now (`None`: no limit).
    pub fn bytes(self) -> Option<u64> {
        match self {
            MemoryLimit::Bytes(b) => Some(b),
            MemoryLimit::Off => None,
            MemoryLimit::Auto => {
                let info = std::fs::read_to_string("/proc/meminfo").ok()?;
                let field = |name: &str| {
                    info.lines()
                        .find_map(|l| l.strip_prefix(name))
                        .and_then(|rest| {
                            rest.trim()
                                .trim_end_matches("kB")
                                .trim()
                                .parse::<u64>()
                                .ok()
                        })
                };
                let kb = field("MemAvailable:").or_else(|| field("MemTotal:"))?;
                Some((kb as f64 * 1024.0 * AUTO_MEMORY_FRACTION) as u64)
            }
        }
    }
}

impl std::str::FromStr for MemoryLimit {
    type Err = SettingsError;
    /// `auto`, `off`, or a size: a number of bytes with an optional
    /// suffix `K`, `M`, `G` or `T` (powers of 1024; `B`, `iB` and lower
    /// case are accepted too).
    ///
    /// ```
    /// use ballcover::settings::MemoryLimit;
    /// assert_eq!("8G".parse::<MemoryLimit>().unwrap(), MemoryLimit::Bytes(8 << 30));
    /// assert_eq!("500M".parse::<MemoryLimit>().unwrap(), MemoryLimit::Bytes(500 << 20));
    /// assert_eq!("1.5GiB".parse::<MemoryLimit>().unwrap(), MemoryLimit::Bytes(3 << 29));
    /// assert_eq!("4096".parse::<MemoryLimit>().unwrap(), MemoryLimit::Bytes(4096));
    /// assert_eq!("auto".parse::<MemoryLimit>().unwrap(), MemoryLimit::Auto);
    /// assert!("0".parse::<MemoryLimit>().is_err());
    /// assert!("8X".parse::<MemoryLimit>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || SettingsError::BadMemoryLimit {
            given: s.to_string(),
        };
        let t = s.trim();
        match t {
            "auto" => return Ok(MemoryLimit::Auto),
            "off" | "none" => return Ok(MemoryLimit::Off),
            _ => {}
        }
        let lower = t.to_ascii_lowercase();
        let body = lower
            .strip_suffix("ib")
            .or_else(|| lower.strip_suffix('b'))
            .unwrap_or(&lower);
        let (num, scale) = match body.chars().last() {
            Some('k') => (&body[..body.len() - 1], 1u64 << 10),
            Some('m') => (&body[..body.len() - 1], 1 << 20),
            Some('g') => (&body[..body.len() - 1], 1 << 30),
            Some('t') => (&body[..body.len() - 1], 1 << 40),
            _ => (body, 1),
        };
        let v: f64 = num.trim().parse().map_err(|_| bad())?;
        let bytes = v * scale as f64;
        if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
            return Err(bad());
        }
        Ok(MemoryLimit::Bytes(bytes as u64))
    }
}

impl std::fmt::Display for MemoryLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MemoryLimit::Auto => f.write_str("auto"),
            MemoryLimit::Off => f.write_str("off"),
            MemoryLimit::Bytes(b) => f.write_str(&display_bytes(*b)),
        }
    }
}

/// A size for people to read: `512 B`, `1.5 KiB`, `740 MiB`, `2.1 GiB`.
///
/// ```
/// assert_eq!(ballcover::settings::display_bytes(3 << 29), "1.5 GiB");
/// assert_eq!(ballcover::settings::display_bytes(100), "100 B");
/// ```
pub fn display_bytes(b: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b as f64;
    let mut k = 0;
    while v >= 1024.0 && k + 1 < units.len() {
        v /= 1024.0;
        k += 1;
    }
    if k == 0 {
        format!("{b} B")
    } else if v >= 100.0 {
        format!("{v:.0} {}", units[k])
    } else {
        format!("{} {}", display_number((v * 10.0).round() / 10.0), units[k])
    }
}

fn default_max_sample_points() -> u64 {
    5_000_000
}

fn default_auto_sample_points() -> u64 {
    30_000
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_vertices: 20_000_000,
            max_faces: 40_000_000,
            max_file_bytes: 4 << 30,
            max_sample_points: default_max_sample_points(),
            auto_sample_points: default_auto_sample_points(),
            memory_limit: MemoryLimit::Auto,
        }
    }
}

/// When the vertex cover is solved in rounds of points
/// ([`crate::pipeline::rounds`]): the first round covers the first point of
/// each grid cell `cell_of_offset` times the offset wide, and the points
/// the balls leave uncovered join the next. Used only when that subset
/// holds at most `max_fraction` of the points (large offsets against the
/// point spacing, where the whole incidence matrix is huge); otherwise the
/// set cover is solved once over all points. The result is a cover of
/// every point either way, and its bounds are proven.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoundSettings {
    /// Grid cell width as a fraction of the offset. Default `0.3` (on the
    /// SO-ARM101's CAD parts at 5 mm, 0.3 took the least time of 0.3, 0.5,
    /// 0.7, 1 and 1.5); `0` turns the rounds off. Must be finite and
    /// `>= 0`.
    pub cell_of_offset: f64,
    /// The rounds are used when the first round's points are at most this
    /// fraction of all points. Default `0.125` (the shared bunny and dragon
    /// at the paper's offsets, up to 3%, stay above it: their tables are
    /// solved once); must be in `(0, 1]`.
    pub max_fraction: f64,
    /// The rounds are also used, whatever the first round's fraction, when
    /// the incidence over all points is estimated (from a sample of the
    /// balls, as `--memory-limit`'s estimate is) at more than this many
    /// nonzeros: a dense mesh at a large offset (a million vertices at 1%:
    /// 2.3e9 nonzeros, about 50 GB) cannot be solved at once. Default
    /// `2.5e8` (about 6 GB at `pipeline::memory::BYTES_PER_NONZERO`; the
    /// scale bench's million vertices at 0.1%, 1.7e8 nonzeros, is solved at
    /// once in 44 s). `0` never forces the rounds. Must be finite and
    /// `>= 0`.
    #[serde(default = "default_direct_max_nonzeros")]
    pub direct_max_nonzeros: f64,
    /// When the first round's incidence over all candidates is estimated at
    /// more than this many nonzeros, the rounds solve over representative
    /// candidates instead (the largest ball of each cell of a grid over the
    /// centres, cells `candidate_cell_of_offset` times the offset wide),
    /// adding a ball wherever a point lies in no representative; and while
    /// the representatives' instance is still estimated above it, both
    /// grids (points and centres) are made coarser together, up to four
    /// times. The lower bound is then proven over every candidate by one
    /// pass over all of them (`pipeline::rounds`). Default `3e7` (the scale
    /// bench's million vertices: at 2% and 3% the first grids fit, 14 and
    /// 11 million nonzeros; at 1% they are made 1.95 times coarser, 17
    /// million; `6e7` there took 37 s instead of 29 for 401 balls instead
    /// of 411). `0` always, and infinity never, thins. Must be `>= 0` (not
    /// NaN).
    #[serde(default = "default_thin_candidates_nonzeros")]
    pub thin_candidates_nonzeros: f64,
    /// The width of the representatives' grid cells as a fraction of the
    /// offset (see `thin_candidates_nonzeros`). Default `0.6` (at 3% on the
    /// scale bench's million vertices: 0.3 gave 134,406 representatives,
    /// 90 balls in 32.5 s; 0.6 gave 29,761, 84 balls in 19.8 s; 1.0 gave
    /// 8,091, 90 balls in 14.9 s); must be finite and `> 0`.
    #[serde(default = "default_candidate_cell_of_offset")]
    pub candidate_cell_of_offset: f64,
    /// Over representatives, the rounds stop after this many: the points
    /// the last one leaves uncovered are then covered by added balls (the
    /// ball holding most of them first) instead of another round. Each
    /// round's cover is a new one with slivers of its own between the
    /// round's points, so the rounds converge slowly (the scale bench's
    /// million vertices at 3%, with a grid of centres half as wide as the
    /// default: 35 rounds of 1.6 s, each adding 0.3-1% of the points). At
    /// 1%, 16 rounds instead of 8 took 37.6 s instead of 28.7 for 402
    /// balls instead of 411. Default 8; at least 1.
    #[serde(default = "default_max_rounds")]
    pub max_rounds: usize,
}

fn default_max_rounds() -> usize {
    8
}

fn default_direct_max_nonzeros() -> f64 {
    2.5e8
}

fn default_thin_candidates_nonzeros() -> f64 {
    3e7
}

fn default_candidate_cell_of_offset() -> f64 {
    0.6
}

impl Default for RoundSettings {
    fn default() -> Self {
        RoundSettings {
            cell_of_offset: 0.3,
            max_fraction: 0.125,
            direct_max_nonzeros: default_direct_max_nonzeros(),
            thin_candidates_nonzeros: default_thin_candidates_nonzeros(),
            candidate_cell_of_offset: default_candidate_cell_of_offset(),
            max_rounds: default_max_rounds(),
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
    /// Coordinates smaller in magnitude than this fraction of the longest
    /// bounding-box edge are set to zero after reading (noise such as
    /// `-3.8e-33`, which would leave the exact predicates' safe exponent
    /// range). Default `1e-20`; `0` turns it off. The number is reported.
    pub snap_relative: f64,
    /// Relative growth of Lemma 1's critical sphere (and shrinking of
    /// Lemma 2's sphere), so that round-off in the constructed Voronoi
    /// vertex never drops a crossing triangle or stretches a label too far.
    /// Default `1e-6`: more candidate triangles, never fewer.
    pub critical_slack: f64,
    /// A point within this fraction of the bounding-box diagonal of the
    /// surface counts as on it: the independent inside oracle
    /// (`certify::inside`) decides nothing there, so checks of ball centres
    /// and of labels skip such points (radius-zero balls sit on their
    /// vertex). Default `1e-9`, far above the round-off of a distance to a
    /// triangle and far below any mesh feature.
    #[serde(default = "default_on_surface_relative")]
    pub on_surface_relative: f64,
    /// On the winding-number path (`--inside winding`), a point whose
    /// generalized winding number is within this of 1/2 is on the solid's
    /// boundary as far as the input can tell (a hole's closing sheet passes
    /// there): it is labelled outside, so never a ball centre, and counted
    /// in the report. Default `1e-3`: the winding number itself is exact
    /// for closed meshes and within about `1e-12` elsewhere, so this is not
    /// a rounding margin but a distance from the level set, where a centre
    /// would sit on the boundary of the solid.
    #[serde(default = "default_winding_level")]
    pub winding_level: f64,
}

fn default_winding_level() -> f64 {
    1e-3
}

fn default_on_surface_relative() -> f64 {
    1e-9
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            zero_volume_relative: 1e-12,
            merge_relative: 1e-10,
            snap_relative: 1e-20,
            critical_slack: 1e-6,
            on_surface_relative: default_on_surface_relative(),
            winding_level: default_winding_level(),
        }
    }
}

/// The offset epsilon by which every candidate ball grows: a percentage of
/// the longest bounding-box edge (as in the paper's tables) or a length in
/// mesh units.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Offset {
    /// Percent of the longest bounding-box edge (`1%`).
    Percent(f64),
    /// A length in mesh units (`0.002`).
    Absolute(f64),
}

impl Offset {
    /// The offset as a length, for a mesh whose longest bounding-box edge is
    /// `bbox_longest_edge`.
    ///
    /// ```
    /// use ballcover::settings::Offset;
    /// assert_eq!("2%".parse::<Offset>().unwrap().length(50.0), 1.0);
    /// assert_eq!("0.25".parse::<Offset>().unwrap().length(50.0), 0.25);
    /// ```
    pub fn length(self, bbox_longest_edge: f64) -> f64 {
        match self {
            Offset::Percent(p) => p / 100.0 * bbox_longest_edge,
            Offset::Absolute(a) => a,
        }
    }

    /// The offset as a percentage of `bbox_longest_edge`.
    pub fn percent(self, bbox_longest_edge: f64) -> f64 {
        match self {
            Offset::Percent(p) => p,
            Offset::Absolute(a) => 100.0 * a / bbox_longest_edge,
        }
    }

    fn value(self) -> f64 {
        match self {
            Offset::Percent(v) | Offset::Absolute(v) => v,
        }
    }

    /// Whether the offset is larger than the longest bounding-box edge
    /// (above 100%): then one ball can hold the whole mesh, and the result
    /// says little about its shape. Commands warn about it.
    ///
    /// ```
    /// use ballcover::settings::Offset;
    /// assert!(Offset::Percent(200.0).exceeds_box(1.0));
    /// assert!(!Offset::Absolute(0.5).exceeds_box(1.0));
    /// assert!(Offset::Absolute(2.0).exceeds_box(1.0));
    /// ```
    pub fn exceeds_box(self, bbox_longest_edge: f64) -> bool {
        self.percent(bbox_longest_edge) > 100.0
    }

    /// Parses a comma-separated list of offsets, each in the syntax of
    /// [`str::parse`] (`1%` or `0.002`).
    ///
    /// ```
    /// use ballcover::settings::Offset;
    /// let v = Offset::parse_list("1%, 3%,0.5").unwrap();
    /// assert_eq!(v, vec![Offset::Percent(1.0), Offset::Percent(3.0), Offset::Absolute(0.5)]);
    /// assert!(Offset::parse_list("1%,-2%").is_err());
    /// ```
    pub fn parse_list(s: &str) -> Result<Vec<Offset>, SettingsError> {
        s.split(',').map(str::parse).collect()
    }
}

/// A number for people to read: at most 10 significant digits (no float
/// noise such as `1.5569800200000001`), the shortest text that reads back
/// to that rounded value, and exponent form (`1e-300`) below `1e-5` (the
/// paper's smallest offset, 0.00001%, prints as it does there) or from `1e9`
/// on, so that no number prints as hundreds of digits.
///
/// ```
/// use ballcover::settings::display_number;
/// assert_eq!(display_number(1.5569800200000001), "1.55698002");
/// assert_eq!(display_number(1e-300), "1e-300");
/// assert_eq!(display_number(0.00001), "0.00001");
/// assert_eq!(display_number(0.000001), "1e-6");
/// assert_eq!(display_number(0.001), "0.001");
/// assert_eq!(display_number(3.0), "3");
/// assert_eq!(display_number(2.5e12), "2.5e12");
/// ```
pub fn display_number(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.9e}").parse().unwrap_or(x);
    let a = rounded.abs();
    if (1e-5..1e9).contains(&a) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// Parses a count given on the command line (`--count`): a whole number
/// at least 1. Negative numbers and zero are refused with a message saying
/// so.
///
/// ```
/// use ballcover::settings::parse_count;
/// assert_eq!(parse_count("12").unwrap(), 12);
/// assert!(parse_count("-3").unwrap_err().to_string().contains("positive"));
/// assert!(parse_count("0").is_err());
/// ```
pub fn parse_count(s: &str) -> Result<usize, SettingsError> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(SettingsError::BadCountText {
            given: s.to_string(),
        }),
    }
}

/// Parses a duration in seconds given on the command line (`--time-limit`):
/// a finite number >= 0.
///
/// ```
/// use ballcover::settings::parse_seconds;
/// assert_eq!(parse_seconds("2.5").unwrap(), 2.5);
/// assert_eq!(parse_seconds("0").unwrap(), 0.0);
/// assert!(parse_seconds("-1").unwrap_err().to_string().contains("positive"));
/// ```
pub fn parse_seconds(s: &str) -> Result<f64, SettingsError> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(SettingsError::BadSeconds {
            given: s.to_string(),
        }),
    }
}

impl std::fmt::Display for Offset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Offset::Percent(p) => write!(f, "{}%", roundtrip_number(*p)),
            Offset::Absolute(a) => write!(f, "{}", roundtrip_number(*a)),
        }
    }
}

/// The shortest text that reads back to `x` exactly, in exponent form for
/// very small or large magnitudes (`1e-300`, never 300 digits), without a
/// trailing `.0` (`3`, `0.25`, `1e-5`).
///
/// ```
/// use ballcover::settings::roundtrip_number;
/// assert_eq!(roundtrip_number(1e-300), "1e-300");
/// assert_eq!(roundtrip_number(3.0), "3");
/// assert_eq!(roundtrip_number(0.1 + 0.2), "0.30000000000000004");
/// ```
pub fn roundtrip_number(x: f64) -> String {
    let s = format!("{x:?}");
    match s.strip_suffix(".0") {
        Some(t) => t.to_string(),
        None => s,
    }
}

impl std::str::FromStr for Offset {
    type Err = SettingsError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let (num, percent) = match t.strip_suffix('%') {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let bad = || SettingsError::BadOffset {
            given: s.to_string(),
        };
        let v: f64 = num.parse().map_err(|_| bad())?;
        let o = if percent {
            Offset::Percent(v)
        } else {
            Offset::Absolute(v)
        };
        o.check().map(|_| o)
    }
}

impl Offset {
    pub(crate) fn check(self) -> Result<(), SettingsError> {
        let v = self.value();
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(SettingsError::BadOffset {
                given: self.to_string(),
            })
        }
    }
}

/// What the chosen balls must cover.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoverTarget {
    /// Every mesh vertex (the paper's problem).
    #[default]
    Vertices,
    /// Every point of every triangle: each triangle's three corners lie in
    /// one common chosen ball, which contains the whole triangle by
    /// convexity. Triangles that no candidate contains get a ball of their
    /// own (their smallest enclosing ball, grown by the offset).
    Surface,
}

impl std::str::FromStr for CoverTarget {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "vertices" => Ok(CoverTarget::Vertices),
            "surface" => Ok(CoverTarget::Surface),
            _ => Err(format!(
                "unknown cover target `{s}`: expected `vertices` or `surface`"
            )),
        }
    }
}

/// How inside and outside are decided (`--inside`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InsideChoice {
    /// The paper's exact ray shooting when the mesh (after the repairs that
    /// keep it one closed manifold: removing degenerate and duplicate
    /// faces, turning an inward surface outward) is a valid single closed
    /// manifold, else the generalized winding number.
    #[default]
    Auto,
    /// The paper's exact ray shooting only: a mesh that is not one closed,
    /// manifold, outward shell is refused (as before `--inside` existed).
    Exact,
    /// The generalized winding number, for every mesh.
    Winding,
}

impl std::str::FromStr for InsideChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(InsideChoice::Auto),
            "exact" => Ok(InsideChoice::Exact),
            "winding" => Ok(InsideChoice::Winding),
            _ => Err(format!(
                "unknown inside method `{s}`: expected `auto`, `exact` or `winding`"
            )),
        }
    }
}

/// How densely the surface is sampled before the poles are computed
/// (`--spacing`): edges longer than the spacing are split at their
/// midpoints (a closed manifold stays one, the surface does not move), so
/// the poles follow the medial axis between the vertices of long
/// triangles, and `--cover surface` needs no oversized ball per triangle.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// With `--cover surface`: no edge longer than 1.5 times the offset
    /// ([`crate::sample::AUTO_SPACING`]; at 1 every triangle would lie in
    /// the grown pole ball of each of its corners), grown where that would
    /// pass [`Limits::auto_sample_points`]. With `--cover vertices`: the
    /// vertices as they are (the paper's problem).
    #[default]
    Auto,
    /// The vertices as they are.
    Off,
    /// No edge longer than this: a percentage of the longest bounding-box
    /// edge or a length in mesh units, as for the offset.
    Max(Offset),
}

impl std::str::FromStr for Spacing {
    type Err = SettingsError;
    /// `auto`, `off` (or `none`), or a length in the offset's syntax.
    ///
    /// ```
    /// use ballcover::settings::{Offset, Spacing};
    /// assert_eq!("auto".parse::<Spacing>().unwrap(), Spacing::Auto);
    /// assert_eq!("off".parse::<Spacing>().unwrap(), Spacing::Off);
    /// assert_eq!("2%".parse::<Spacing>().unwrap(), Spacing::Max(Offset::Percent(2.0)));
    /// assert!("-1".parse::<Spacing>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "auto" => Ok(Spacing::Auto),
            "off" | "none" => Ok(Spacing::Off),
            t => t
                .parse()
                .map(Spacing::Max)
                .map_err(|_| SettingsError::BadSpacing {
                    given: s.to_string(),
                }),
        }
    }
}

impl std::fmt::Display for Spacing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Spacing::Auto => f.write_str("auto"),
            Spacing::Off => f.write_str("off"),
            Spacing::Max(o) => write!(f, "{o}"),
        }
    }
}

/// Every setting of the pipeline.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// The offset epsilon added to every candidate ball's radius. Default
    /// `1%` of the longest bounding-box edge.
    pub offset: Offset,
    /// Label every Voronoi vertex (not only those the pole search needs)
    /// and compare each label with the independent oracle of
    /// `certify::inside`. Default `false`: slower, for checking.
    pub check_labels: bool,
    /// What the balls must cover. Default: the vertices.
    pub target: CoverTarget,
    /// The set-cover solver's settings (exactness threshold, limits,
    /// bounds).
    pub cover: crate::cover::CoverSettings,
    /// Sampling effort of the quality metrics in reports (surface
    /// coverage, protrusion, volume ratio); `None` skips them.
    pub quality: Option<crate::certify::metrics::MetricSettings>,
    /// Input size limits.
    pub limits: Limits,
    /// Numerical tolerances.
    pub tolerances: Tolerances,
    /// Accept a mesh whose only defect is inward orientation (negative
    /// volume) by flipping every triangle. Default `false`: such a mesh is
    /// rejected unless the user asks for the fix.
    pub fix_orientation: bool,
    /// `--count N` ([`approx_count`](crate::pipeline::approx_count)): the
    /// offset search stops when its bracket's upper end is within a factor
    /// `1 +` this of its lower end. Default `0.01` (1%); must be a finite
    /// number > 0.
    #[serde(default = "default_count_precision")]
    pub count_precision: f64,
    /// How inside and outside are decided. Default [`InsideChoice::Auto`].
    #[serde(default)]
    pub inside: InsideChoice,
    /// Every coordinate is multiplied by this on reading (`--scale`;
    /// `0.001` turns millimetres into metres); reports and outputs are in
    /// the scaled units. Default `1`; must be finite and positive.
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Surface sampling before the poles (`--spacing`). Default
    /// [`Spacing::Auto`].
    #[serde(default)]
    pub spacing: Spacing,
    /// With `--cover surface`: after the cover the chosen balls are made
    /// tighter (`pipeline::tighten`): each shrinks to what its share of the
    /// triangles needs, then to the parts no other ball holds (a ball that
    /// needs none is dropped). The balls are checked again after. Default
    /// `true`; `false` keeps the paper's radius (pole radius plus offset)
    /// and pole, and turns [`Settings::fit`] off too.
    #[serde(default = "default_shrink")]
    pub shrink: bool,
    /// With `--cover surface` and [`Settings::shrink`]: each chosen ball
    /// also moves, first to the inner pole that holds its share of the
    /// triangles with the least outside cap ([`crate::fit::fit`]), and at
    /// the end by a descent on the union's outside volume
    /// ([`crate::fit::descend`]). Default `true`; `false` keeps every ball
    /// at the pole it was grown from.
    #[serde(default = "default_shrink")]
    pub fit: bool,
    /// When the vertex cover is solved in rounds of points (large offsets).
    #[serde(default)]
    pub rounds: RoundSettings,
}

fn default_shrink() -> bool {
    true
}

fn default_scale() -> f64 {
    1.0
}

fn default_count_precision() -> f64 {
    0.01
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            offset: Offset::Percent(1.0),
            check_labels: false,
            target: CoverTarget::Vertices,
            cover: crate::cover::CoverSettings::default(),
            quality: Some(crate::certify::metrics::MetricSettings::default()),
            limits: Limits::default(),
            tolerances: Tolerances::default(),
            fix_orientation: false,
            count_precision: default_count_precision(),
            inside: InsideChoice::Auto,
            scale: default_scale(),
            spacing: Spacing::Auto,
            shrink: default_shrink(),
            fit: default_shrink(),
            rounds: RoundSettings::default(),
        }
    }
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
            ("limits.max_sample_points", l.max_sample_points),
            ("limits.auto_sample_points", l.auto_sample_points),
        ] {
            if value == 0 {
                return Err(SettingsError::ZeroLimit { name, value });
            }
        }
        if self.limits.memory_limit == MemoryLimit::Bytes(0) {
            return Err(SettingsError::ZeroLimit {
                name: "limits.memory_limit",
                value: 0,
            });
        }
        self.offset.check()?;
        if let Spacing::Max(o) = self.spacing {
            o.check().map_err(|_| SettingsError::BadSpacing {
                given: o.to_string(),
            })?;
        }
        self.cover.validate()?;
        let t = &self.tolerances;
        for (name, value) in [
            ("tolerances.zero_volume_relative", t.zero_volume_relative),
            ("tolerances.merge_relative", t.merge_relative),
            ("tolerances.snap_relative", t.snap_relative),
            ("tolerances.critical_slack", t.critical_slack),
            ("tolerances.on_surface_relative", t.on_surface_relative),
            ("tolerances.winding_level", t.winding_level),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SettingsError::BadTolerance { name, value });
            }
        }
        if !(self.count_precision.is_finite() && self.count_precision > 0.0) {
            return Err(SettingsError::BadCountPrecision(self.count_precision));
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(SettingsError::BadScale(self.scale));
        }
        let r = &self.rounds;
        if !(r.cell_of_offset.is_finite() && r.cell_of_offset >= 0.0) {
            return Err(SettingsError::BadRounds {
                name: "cell_of_offset",
                want: "a finite number >= 0",
                value: r.cell_of_offset,
            });
        }
        if !(r.max_fraction > 0.0 && r.max_fraction <= 1.0) {
            return Err(SettingsError::BadRounds {
                name: "max_fraction",
                want: "in (0, 1]",
                value: r.max_fraction,
            });
        }
        if !(r.direct_max_nonzeros.is_finite() && r.direct_max_nonzeros >= 0.0) {
            return Err(SettingsError::BadRounds {
                name: "direct_max_nonzeros",
                want: "a finite number >= 0",
                value: r.direct_max_nonzeros,
            });
        }
        if r.thin_candidates_nonzeros.is_nan() || r.thin_candidates_nonzeros < 0.0 {
            return Err(SettingsError::BadRounds {
                name: "thin_candidates_nonzeros",
                want: "a number >= 0",
                value: r.thin_candidates_nonzeros,
            });
        }
        if r.max_rounds == 0 {
            return Err(SettingsError::BadRounds {
                name: "max_rounds",
                want: "at least 1",
                value: 0.0,
            });
        }
        if !(r.candidate_cell_of_offset.is_finite() && r.candidate_cell_of_offset > 0.0) {
            return Err(SettingsError::BadRounds {
                name: "candidate_cell_of_offset",
                want: "a finite number > 0",
                value: r.candidate_cell_of_offset,
            });
        }
        Ok(())
    }
}

/// The set-cover engine and its time budgets as every command that computes
/// balls takes them (`--engine`, `--time-limit`, `--highs-time-limit`).
/// The CLI and the Python package both put them into [`Settings`] through
/// [`SolverOptions::apply`], so that the two check and default them alike.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// The exact and LP engine. Default [`Engine::BranchAndBound`](crate::cover::Engine::BranchAndBound) (`rust`).
    pub engine: crate::cover::Engine,
    /// Wall-clock limit of all the set covers of one call together, in
    /// seconds. Default [`CoverSettings::time_limit_s`](crate::cover::CoverSettings::time_limit_s)'s.
    pub time_limit_s: f64,
    /// With the HiGHS engine, the limit of each HiGHS solve, in seconds;
    /// `None` keeps [`CoverSettings::highs_time_limit_s`](crate::cover::CoverSettings::highs_time_limit_s)'s default.
    pub highs_time_limit_s: Option<f64>,
    /// The anytime mode ([`CoverSettings::anytime`](crate::cover::CoverSettings::anytime)):
    /// spend the time limit improving the cover and its bound. Default
    /// `false`.
    pub anytime: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        let c = crate::cover::CoverSettings::default();
        SolverOptions {
            engine: c.engine,
            time_limit_s: c.time_limit_s,
            highs_time_limit_s: None,
            anytime: c.anytime,
        }
    }
}

impl SolverOptions {
    /// Puts the engine and its budgets into `settings`. A HiGHS time limit
    /// is an error in a build without HiGHS ([`SettingsError::NoHighs`]);
    /// with HiGHS built but another engine chosen it only does nothing, and
    /// the returned warning says so.
    ///
    /// ```
    /// use ballcover::settings::{Settings, SolverOptions};
    /// let mut s = Settings::default();
    /// let o = SolverOptions { time_limit_s: 5.0, ..SolverOptions::default() };
    /// assert_eq!(o.apply(&mut s).unwrap(), None);
    /// assert_eq!(s.cover.time_limit_s, 5.0);
    /// ```
    pub fn apply(&self, settings: &mut Settings) -> Result<Option<String>, SettingsError> {
        use crate::cover::Engine;
        settings.cover.engine = self.engine;
        settings.cover.time_limit_s = self.time_limit_s;
        settings.cover.anytime = self.anytime;
        let mut warning = None;
        if let Some(t) = self.highs_time_limit_s {
            if !Engine::Highs.available() {
                return Err(SettingsError::NoHighs);
            }
            if self.engine != Engine::Highs {
                warning = Some(
                    "a HiGHS time limit (--highs-time-limit) has no effect without the HiGHS engine (--engine highs)"
                        .to_string(),
                );
            }
            settings.cover.highs_time_limit_s = t;
        }
        Ok(warning)
    }
}
