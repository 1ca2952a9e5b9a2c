//! A line plot of ball counts against the offset (log x axis), drawn by a
//! tiny rasterizer with a built-in 5x7 bitmap font.

use super::render::Image;
use super::ExportError;
use std::path::Path;

/// One offset of a count table. Missing counts are `None` (not drawn).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountRow {
    /// The offset in percent of the longest bounding-box edge (> 0).
    pub offset_percent: f64,
    /// Balls chosen by the greedy pick.
    pub greedy: Option<f64>,
    /// Balls chosen by the hybrid (reductions + exact + greedy) solver.
    pub hybrid: Option<f64>,
    /// The best lower bound on the optimum.
    pub lower_bound: Option<f64>,
}

impl From<(f64, usize, usize, f64)> for CountRow {
    fn from((o, g, h, l): (f64, usize, usize, f64)) -> Self {
        CountRow {
            offset_percent: o,
            greedy: Some(g as f64),
            hybrid: Some(h as f64),
            lower_bound: Some(l),
        }
    }
}

impl From<(f64, f64, f64, f64)> for CountRow {
    fn from((o, g, h, l): (f64, f64, f64, f64)) -> Self {
        CountRow {
            offset_percent: o,
            greedy: Some(g),
            hybrid: Some(h),
            lower_bound: Some(l),
        }
    }
}

const FONT_CHARS: &str = "0123456789.%-() abcdefghiklmnoprstuvwxyz";
#[rustfmt::skip]
const FONT: [[u8; 7]; 40] = [
    [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110], // 0
    [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110], // 1
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111], // 2
    [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110], // 3
    [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010], // 4
    [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110], // 5
    [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110], // 6
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000], // 7
    [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110], // 8
    [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100], // 9
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100], // .
    [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011], // %
    [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000], // -
    [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010], // (
    [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000], // )
    [0, 0, 0, 0, 0, 0, 0],                                           // space
    [0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111], // a
    [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110], // b
    [0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110], // c
    [0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111], // d
    [0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110], // e
    [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000], // f
    [0b00000, 0b01111, 0b10001, 0b01111, 0b00001, 0b10001, 0b01110], // g
    [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001], // h
    [0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110], // i
    [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010], // k
    [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110], // l
    [0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001], // m
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001], // n
    [0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110], // o
    [0b00000, 0b00000, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000], // p
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000], // r
    [0b00000, 0b00000, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110], // s
    [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110], // t
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101], // u
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100], // v
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010], // w
    [0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001], // x
    [0b00000, 0b00000, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110], // y
    [0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111], // z
];

/// Text width in pixels at scale `s`.
fn text_width(t: &str, s: i64) -> i64 {
    t.chars().count() as i64 * 6 * s - s
}

/// Draws `t` with its top-left corner at `(x, y)`; unknown characters are blank.
fn text(img: &mut Image, x: i64, y: i64, t: &str, s: i64, c: [u8; 3]) {
    for (k, ch) in t.chars().enumerate() {
        let Some(g) = FONT_CHARS.find(ch.to_ascii_lowercase()) else {
            continue;
        };
        for (row, bits) in FONT[g].iter().enumerate() {
            for col in 0..5 {
                if bits & (1 << (4 - col)) != 0 {
                    for dy in 0..s {
                        for dx in 0..s {
                            img.set(
                                x + k as i64 * 6 * s + col * s + dx,
                                y + row as i64 * s + dy,
                                c,
                            );
                        }
                    }
                }
            }
        }
    }
}

fn rect(img: &mut Image, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
    for y in y0.min(y1)..=y0.max(y1) {
        for x in x0.min(x1)..=x0.max(x1) {
            img.set(x, y, c);
        }
    }
}

fn disc(img: &mut Image, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
    let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
    let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (dx, dy) = (x as f64 - cx, y as f64 - cy);
            if dx * dx + dy * dy <= r * r {
                img.set(x, y, c);
            }
        }
    }
}

fn line(img: &mut Image, a: (f64, f64), b: (f64, f64), width: f64, c: [u8; 3]) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
        .ceil()
        .max(1.0) as usize;
    for i in 0..=steps {
        let t = i as f64 / steps as f64;
        disc(
            img,
            a.0 + (b.0 - a.0) * t,
            a.1 + (b.1 - a.1) * t,
            width / 2.0,
            c,
        );
    }
}

#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Square,
    Triangle,
}

fn marker(img: &mut Image, x: f64, y: f64, m: Marker, c: [u8; 3]) {
    match m {
        Marker::Circle => disc(img, x, y, 5.0, c),
        Marker::Square => rect(
            img,
            (x - 4.0).round() as i64,
            (y - 4.0).round() as i64,
            (x + 4.0).round() as i64,
            (y + 4.0).round() as i64,
            c,
        ),
        Marker::Triangle => {
            for row in 0..10 {
                let half = row as f64 * 0.55;
                let yy = (y - 5.0 + row as f64).round() as i64;
                rect(
                    img,
                    (x - half).round() as i64,
                    yy,
                    (x + half).round() as i64,
                    yy,
                    c,
                );
            }
        }
    }
}

/// A "nice" step (1, 2 or 5 times a power of ten) for about `n` ticks up to `max`.
fn nice_step(max: f64, n: f64) -> f64 {
    let raw = (max / n).max(1e-300);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * p
}

/// A decimal label of a power of ten `10^k` (`0.001`, `1`, `100`).
fn decade_label(k: i32) -> String {
    if k >= 0 {
        format!("{}", 10u64.saturating_pow(k as u32))
    } else {
        format!("0.{}1", "0".repeat((-k - 1) as usize))
    }
}

/// Draws the plot: counts (greedy, hybrid, best lower bound) against the
/// offset on a log axis. Rows with a non-positive or non-finite offset are
/// skipped; rows are drawn in order of offset.
pub fn render_counts(rows: &[CountRow], width: u32, height: u32) -> Result<Image, ExportError> {
    if !(200..=8192).contains(&width) || !(150..=8192).contains(&height) {
        return Err(ExportError::Option(format!(
            "plot size {width}x{height} must be between 200x150 and 8192x8192"
        )));
    }
    let mut rows: Vec<CountRow> = rows
        .iter()
        .copied()
        .filter(|r| r.offset_percent.is_finite() && r.offset_percent > 0.0)
        .collect();
    rows.sort_by(|a, b| a.offset_percent.total_cmp(&b.offset_percent));
    let mut img = Image::new(width, height, [255, 255, 255]);
    let (w, h) = (i64::from(width), i64::from(height));
    let (left, right, top, bottom) = (80i64, w - 24, 40i64, h - 60);
    let (ink, grid) = ([40, 40, 40], [228, 228, 232]);

    let (mut k0, mut k1) = (0i32, 1i32);
    if let (Some(a), Some(b)) = (rows.first(), rows.last()) {
        k0 = a.offset_percent.log10().floor() as i32;
        k1 = b.offset_percent.log10().ceil() as i32;
        if k1 <= k0 {
            k1 = k0 + 1;
        }
    }
    let ymax_data = rows
        .iter()
        .flat_map(|r| [r.greedy, r.hybrid, r.lower_bound])
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let step = nice_step(ymax_data.max(1.0), 5.0);
    let ymax = (ymax_data / step).ceil().max(1.0) * step;

    let px = |o: f64| {
        left as f64 + (o.log10() - f64::from(k0)) / f64::from(k1 - k0) * (right - left) as f64
    };
    let py = |v: f64| bottom as f64 - v / ymax * (bottom - top) as f64;

    // Grid, ticks and labels.
    let mut v = 0.0;
    while v <= ymax * (1.0 + 1e-9) {
        let y = py(v).round() as i64;
        rect(&mut img, left, y, right, y, grid);
        rect(&mut img, left - 6, y, left, y, ink);
        let label = format!("{}", v.round() as i64);
        text(
            &mut img,
            left - 10 - text_width(&label, 2),
            y - 7,
            &label,
            2,
            ink,
        );
        v += step;
    }
    for k in k0..=k1 {
        let x = px(10f64.powi(k)).round() as i64;
        rect(&mut img, x, top, x, bottom, grid);
        rect(&mut img, x, bottom, x, bottom + 6, ink);
        let label = decade_label(k);
        text(
            &mut img,
            x - text_width(&label, 2) / 2,
            bottom + 12,
            &label,
            2,
            ink,
        );
        if k < k1 {
            for m in 2..10 {
                let xm = px(f64::from(m) * 10f64.powi(k)).round() as i64;
                rect(&mut img, xm, bottom, xm, bottom + 3, ink);
            }
        }
    }
    rect(&mut img, left, top, left, bottom, ink);
    rect(&mut img, left, bottom, right, bottom, ink);
    let xlabel = "offset (%)";
    text(
        &mut img,
        (left + right) / 2 - text_width(xlabel, 2) / 2,
        bottom + 36,
        xlabel,
        2,
        ink,
    );
    text(&mut img, left - 60, top - 30, "balls", 2, ink);

    // Series.
    type Get = fn(&CountRow) -> Option<f64>;
    let series: [(&str, Get, [u8; 3], Marker); 3] = [
        ("greedy", |r| r.greedy, [230, 120, 30], Marker::Circle),
        ("hybrid", |r| r.hybrid, [40, 100, 200], Marker::Square),
        (
            "lower bound",
            |r| r.lower_bound,
            [40, 150, 70],
            Marker::Triangle,
        ),
    ];
    for (_, get, c, m) in &series {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                get(r)
                    .filter(|v| v.is_finite())
                    .map(|v| (px(r.offset_percent), py(v)))
            })
            .collect();
        for pair in pts.windows(2) {
            line(&mut img, pair[0], pair[1], 2.5, *c);
        }
        for &(x, y) in &pts {
            marker(&mut img, x, y, *m, *c);
        }
    }

    // Legend, top right inside the plot area.
    let lw = 200i64;
    let (lx, ly) = (right - lw - 10, top + 10);
    rect(&mut img, lx, ly, lx + lw, ly + 86, [250, 250, 250]);
    for (x0, y0, x1, y1) in [
        (lx, ly, lx + lw, ly),
        (lx, ly + 86, lx + lw, ly + 86),
        (lx, ly, lx, ly + 86),
        (lx + lw, ly, lx + lw, ly + 86),
    ] {
        rect(&mut img, x0, y0, x1, y1, [180, 180, 180]);
    }
    for (i, (name, _, c, m)) in series.iter().enumerate() {
        let y = (ly + 18 + 25 * i as i64) as f64;
        line(
            &mut img,
            (lx as f64 + 10.0, y),
            (lx as f64 + 46.0, y),
            2.5,
            *c,
        );
        marker(&mut img, lx as f64 + 28.0, y, *m, *c);
        text(&mut img, lx + 56, y as i64 - 7, name, 2, ink);
    }
    Ok(img)
}

/// Writes the count plot (800x500 PNG) to `path`, whole or not at all.
pub fn plot_counts(rows: &[CountRow], path: &Path, protect: &[&Path]) -> Result<(), ExportError> {
    let img = render_counts(rows, 800, 500)?;
    super::write_picture(path, &img, protect)
}
