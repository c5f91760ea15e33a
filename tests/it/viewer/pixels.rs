//! What a person checks on a screenshot, as numbers: how much of a panel is its background, how
//! many colours draw on it, and whether a plotted series spans the plot and moves.

/// An RGB image, rows top to bottom.
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// `width * height` pixels.
    pub rgb: Vec<[u8; 3]>,
}

impl Image {
    /// Reads a PNG (8-bit RGB or RGBA, as Chromium writes them).
    pub fn read(path: &std::path::Path) -> Image {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).expect("a PNG frame");
        let channels = info.color_type.samples();
        assert!(channels >= 3, "{}: a grey PNG", path.display());
        let rgb = buf[..info.buffer_size()]
            .chunks_exact(channels)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Image {
            width: info.width as usize,
            height: info.height as usize,
            rgb,
        }
    }

    fn at(&self, x: usize, y: usize) -> [u8; 3] {
        self.rgb[y * self.width + x]
    }
}

/// The largest difference of one channel.
fn distance(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap()
}

/// `#rrggbb` as RGB.
pub fn hex(s: &str) -> [u8; 3] {
    let v = u32::from_str_radix(s.trim_start_matches('#'), 16).expect("a #rrggbb colour");
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

/// The share of the pixels within `tolerance` of `colour`.
pub fn share_of(img: &Image, colour: [u8; 3], tolerance: u8) -> f64 {
    let n = img
        .rgb
        .iter()
        .filter(|&&p| distance(p, colour) <= tolerance)
        .count();
    n as f64 / img.rgb.len() as f64
}

/// The hue of a pixel in degrees, if it is a colour: saturation (max - min) / max of at least
/// `min_saturation` and not near black (greys, black and white have none).
fn hue(p: [u8; 3], min_saturation: f64) -> Option<f64> {
    let [r, g, b] = p.map(f64::from);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    if max < 60.0 || d < min_saturation * max {
        return None;
    }
    let h = if max == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    };
    Some(h * 60.0)
}

/// The saturated colours of an image, by hue in 12 sectors of 30 degrees: the sectors that hold
/// at least `min_share` of its pixels (greys, black and white are left out).
pub fn hue_sectors(img: &Image, min_share: f64) -> Vec<usize> {
    let mut counts = [0usize; 12];
    for h in img.rgb.iter().filter_map(|&p| hue(p, 0.3)) {
        counts[((h / 30.0) as usize).min(11)] += 1;
    }
    let total = img.rgb.len() as f64;
    (0..12)
        .filter(|&k| counts[k] as f64 / total >= min_share)
        .collect()
}

/// How a series of one colour lies on a plot.
#[derive(Debug)]
pub struct Trace {
    /// The share of the image's columns that hold the colour.
    pub columns: f64,
    /// How far the curve moves \[px\]: the 5 %-95 % range of the rows of its pixels. A flat
    /// line, anti-aliased, spans 1-3 rows.
    pub spread_px: f64,
}

/// Where the pixels of `colour`'s hue lie (within 15 degrees, and a saturation of at least
/// 0.2, so that a thin anti-aliased line on a light plot still counts). The leftmost 5 % of
/// the columns are left out: there a legend's swatches and the y axis' labels sit.
pub fn trace(img: &Image, colour: [u8; 3]) -> Trace {
    let want = hue(colour, 0.3).expect("a saturated colour");
    let near = |p| {
        hue(p, 0.2).is_some_and(|h| {
            let d = (h - want).abs();
            d.min(360.0 - d) <= 15.0
        })
    };
    let first = img.width / 20;
    let mut rows = Vec::new();
    let mut columns = 0;
    for x in first..img.width {
        let before = rows.len();
        rows.extend((0..img.height).filter(|&y| near(img.at(x, y))));
        columns += usize::from(rows.len() > before);
    }
    if rows.is_empty() {
        return Trace {
            columns: 0.0,
            spread_px: 0.0,
        };
    }
    rows.sort_unstable();
    let q = |p: f64| rows[((rows.len() - 1) as f64 * p).round() as usize] as f64;
    Trace {
        columns: columns as f64 / img.width as f64,
        spread_px: q(0.95) - q(0.05),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canvas(w: usize, h: usize, bg: [u8; 3]) -> Image {
        Image {
            width: w,
            height: h,
            rgb: vec![bg; w * h],
        }
    }

    fn put(img: &mut Image, x: usize, y: usize, c: [u8; 3]) {
        let w = img.width;
        img.rgb[y * w + x] = c;
    }

    #[test]
    fn a_sine_spans_and_moves_a_flat_line_does_not() {
        let blue = hex("#4e98e2");
        let mut moving = canvas(200, 100, [255; 3]);
        let mut flat = canvas(200, 100, [255; 3]);
        for x in 0..200 {
            let y = 50.0 + 30.0 * (x as f64 / 10.0).sin();
            put(&mut moving, x, y as usize, blue);
            put(&mut flat, x, 90, blue);
        }
        let m = trace(&moving, blue);
        assert!(m.columns > 0.9 && m.spread_px > 40.0, "{m:?}");
        let f = trace(&flat, blue);
        assert!(f.columns > 0.9 && f.spread_px < 1.0, "{f:?}");
        // A legend swatch alone covers few columns.
        let mut swatch = canvas(200, 100, [255; 3]);
        for x in 5..12 {
            for y in 5..12 {
                put(&mut swatch, x, y, blue);
            }
        }
        assert!(trace(&swatch, blue).columns < 0.05);
        // The orange series is not the blue one; a paler (anti-aliased) blue still is.
        assert_eq!(trace(&moving, hex("#f5774d")).columns, 0.0);
        let mut pale = canvas(200, 100, [240; 3]);
        for x in 0..200 {
            put(&mut pale, x, 50, [170, 200, 235]);
        }
        assert!(trace(&pale, blue).columns > 0.9);
    }

    #[test]
    fn hues_are_counted_per_sector_and_greys_are_not() {
        let mut img = canvas(100, 100, [0x20, 0x20, 0x28]);
        for y in 0..20 {
            for x in 0..100 {
                put(&mut img, x, y, hex("#4cd964")); // green
                put(&mut img, x, y + 40, [200, 200, 200]); // grey
            }
        }
        assert_eq!(hue_sectors(&img, 0.01).len(), 1);
        for x in 0..100 {
            put(&mut img, x, 80, hex("#f5774d")); // orange
        }
        assert_eq!(hue_sectors(&img, 0.005).len(), 2);
        assert!((share_of(&img, [0x20, 0x20, 0x28], 4) - 0.59).abs() < 1e-9);
    }
}
