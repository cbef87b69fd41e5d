//! Colour maps for the report's pictures: the perceptually uniform matplotlib maps (viridis, magma,
//! inferno, plasma; van der Walt & Smith, CC0 — 33 of their 256 entries, linearly interpolated), a
//! grey ramp, and ColorBrewer's diverging RdBu for signed quantities such as χ_eff. A `_r` suffix
//! reverses any of them.

use std::fmt;
use std::str::FromStr;

/// Every 8th entry (and the last) of the 256-entry tables, so anchor k sits at t = 8k/255 (t = 1 last).
const VIRIDIS: [[u8; 3]; 33] = [
    [68, 1, 84],
    [71, 13, 96],
    [72, 24, 106],
    [72, 35, 116],
    [71, 45, 123],
    [69, 55, 129],
    [66, 64, 134],
    [62, 73, 137],
    [59, 82, 139],
    [55, 91, 141],
    [51, 99, 141],
    [47, 107, 142],
    [44, 114, 142],
    [41, 122, 142],
    [38, 130, 142],
    [35, 137, 142],
    [33, 145, 140],
    [31, 152, 139],
    [31, 160, 136],
    [34, 167, 133],
    [40, 174, 128],
    [50, 182, 122],
    [63, 188, 115],
    [78, 195, 107],
    [94, 201, 98],
    [112, 207, 87],
    [132, 212, 75],
    [152, 216, 62],
    [173, 220, 48],
    [194, 223, 35],
    [216, 226, 25],
    [236, 229, 27],
    [253, 231, 37],
];

const MAGMA: [[u8; 3]; 33] = [
    [0, 0, 4],
    [3, 3, 18],
    [10, 8, 34],
    [19, 13, 52],
    [29, 17, 71],
    [41, 17, 90],
    [54, 16, 107],
    [68, 15, 118],
    [81, 18, 124],
    [93, 23, 127],
    [106, 28, 129],
    [118, 33, 129],
    [131, 38, 129],
    [144, 42, 129],
    [156, 46, 127],
    [170, 51, 125],
    [183, 55, 121],
    [196, 60, 117],
    [208, 65, 111],
    [220, 72, 105],
    [231, 82, 99],
    [239, 93, 94],
    [245, 107, 92],
    [249, 121, 93],
    [252, 137, 97],
    [253, 152, 105],
    [254, 167, 114],
    [254, 182, 124],
    [254, 196, 136],
    [254, 211, 149],
    [253, 226, 163],
    [252, 240, 178],
    [252, 253, 191],
];

const INFERNO: [[u8; 3]; 33] = [
    [0, 0, 4],
    [4, 3, 18],
    [11, 7, 36],
    [21, 11, 55],
    [33, 12, 74],
    [47, 10, 91],
    [61, 9, 101],
    [74, 12, 107],
    [87, 16, 110],
    [100, 21, 110],
    [113, 25, 110],
    [125, 30, 109],
    [138, 34, 106],
    [151, 39, 102],
    [163, 44, 97],
    [176, 49, 91],
    [188, 55, 84],
    [199, 62, 76],
    [210, 70, 68],
    [219, 80, 59],
    [228, 90, 49],
    [235, 102, 40],
    [241, 115, 29],
    [246, 128, 19],
    [249, 142, 9],
    [251, 157, 7],
    [252, 172, 17],
    [251, 188, 33],
    [249, 203, 53],
    [245, 219, 76],
    [242, 234, 105],
    [243, 246, 138],
    [252, 255, 164],
];

const PLASMA: [[u8; 3]; 33] = [
    [13, 8, 135],
    [34, 6, 144],
    [49, 5, 151],
    [63, 4, 156],
    [76, 2, 161],
    [89, 1, 165],
    [102, 0, 167],
    [114, 1, 168],
    [126, 3, 168],
    [138, 9, 165],
    [149, 17, 161],
    [160, 26, 156],
    [170, 35, 149],
    [179, 44, 142],
    [188, 53, 135],
    [196, 62, 127],
    [204, 71, 120],
    [211, 81, 113],
    [218, 90, 106],
    [224, 99, 99],
    [230, 108, 92],
    [235, 118, 85],
    [240, 128, 78],
    [245, 139, 71],
    [248, 149, 64],
    [251, 161, 57],
    [253, 172, 51],
    [254, 184, 44],
    [253, 197, 39],
    [252, 210, 37],
    [248, 223, 37],
    [244, 237, 39],
    [240, 249, 33],
];

/// ColorBrewer RdBu (11 classes), red (low) to blue (high), evenly spaced.
const RDBU: [[u8; 3]; 11] = [
    [103, 0, 31],
    [178, 24, 43],
    [214, 96, 77],
    [244, 165, 130],
    [253, 219, 199],
    [247, 247, 247],
    [209, 229, 240],
    [146, 197, 222],
    [67, 147, 195],
    [33, 102, 172],
    [5, 48, 97],
];

/// The base maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColormapKind {
    Viridis,
    Magma,
    Inferno,
    Plasma,
    Gray,
    RdBu,
}

/// A colour map: a base map, possibly reversed (in files: its name, e.g. `viridis_r`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct Colormap {
    pub kind: ColormapKind,
    pub reversed: bool,
}

/// Names accepted by [`Colormap::from_str`] (each also with a `_r` suffix).
pub const COLORMAP_NAMES: &[&str] = &["viridis", "magma", "inferno", "plasma", "gray", "rdbu"];

impl Colormap {
    pub const VIRIDIS: Colormap = Colormap { kind: ColormapKind::Viridis, reversed: false };
    pub const RDBU: Colormap = Colormap { kind: ColormapKind::RdBu, reversed: false };

    /// The colour at t ∈ [0, 1] (clamped; NaN gives the low end).
    pub fn rgb(&self, t: f64) -> (u8, u8, u8) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let t = if self.reversed { 1.0 - t } else { t };
        match self.kind {
            ColormapKind::Viridis => table_256(&VIRIDIS, t),
            ColormapKind::Magma => table_256(&MAGMA, t),
            ColormapKind::Inferno => table_256(&INFERNO, t),
            ColormapKind::Plasma => table_256(&PLASMA, t),
            ColormapKind::Gray => {
                let v = (30.0 + 215.0 * t).round() as u8;
                (v, v, v)
            }
            ColormapKind::RdBu => even(&RDBU, t),
        }
    }

    /// The colour of `value` on the scale [lo, hi].
    pub fn rgb_scaled(&self, value: f64, lo: f64, hi: f64) -> (u8, u8, u8) {
        let span = hi - lo;
        self.rgb(if span > 0.0 { (value - lo) / span } else { 1.0 })
    }

    /// The map's name as [`Colormap::from_str`] reads it.
    pub fn name(&self) -> String {
        let base = match self.kind {
            ColormapKind::Viridis => "viridis",
            ColormapKind::Magma => "magma",
            ColormapKind::Inferno => "inferno",
            ColormapKind::Plasma => "plasma",
            ColormapKind::Gray => "gray",
            ColormapKind::RdBu => "rdbu",
        };
        if self.reversed {
            format!("{base}_r")
        } else {
            base.to_string()
        }
    }
}

impl fmt::Display for Colormap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Colormap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        let (base, reversed) = match lower.strip_suffix("_r") {
            Some(b) => (b, true),
            None => (lower.as_str(), false),
        };
        let kind = match base {
            "viridis" => ColormapKind::Viridis,
            "magma" => ColormapKind::Magma,
            "inferno" => ColormapKind::Inferno,
            "plasma" => ColormapKind::Plasma,
            "gray" | "grey" => ColormapKind::Gray,
            "rdbu" => ColormapKind::RdBu,
            _ => {
                return Err(format!(
                    "unknown colour map '{s}' (known: {}; add _r to reverse)",
                    COLORMAP_NAMES.join(", ")
                ))
            }
        };
        Ok(Colormap { kind, reversed })
    }
}

fn lerp(a: [u8; 3], b: [u8; 3], f: f64) -> (u8, u8, u8) {
    let c = |i: usize| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * f).round().clamp(0.0, 255.0) as u8;
    (c(0), c(1), c(2))
}

/// Anchors at 8k/255 of a 256-entry map, the last at 1.
fn table_256(anchors: &[[u8; 3]; 33], t: f64) -> (u8, u8, u8) {
    let x = t * 255.0 / 8.0;
    let k = (x.floor() as usize).min(31);
    let (x0, x1) = (k as f64, if k == 31 { 255.0 / 8.0 } else { (k + 1) as f64 });
    lerp(anchors[k], anchors[k + 1], ((x - x0) / (x1 - x0)).clamp(0.0, 1.0))
}

/// Evenly spaced anchors.
fn even(anchors: &[[u8; 3]], t: f64) -> (u8, u8, u8) {
    let n = anchors.len() - 1;
    let x = t * n as f64;
    let k = (x.floor() as usize).min(n - 1);
    lerp(anchors[k], anchors[k + 1], x - k as f64)
}

impl From<Colormap> for String {
    fn from(c: Colormap) -> Self {
        c.name()
    }
}

impl TryFrom<String> for Colormap {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_match_the_tables_and_names_round_trip() {
        let v = Colormap::VIRIDIS;
        assert_eq!(v.rgb(0.0), (68, 1, 84));
        assert_eq!(v.rgb(1.0), (253, 231, 37));
        assert_eq!(v.rgb(f64::NAN), (68, 1, 84));
        let r: Colormap = "Viridis_r".parse().unwrap();
        assert_eq!(r.rgb(0.0), (253, 231, 37));
        for n in COLORMAP_NAMES {
            let c: Colormap = n.parse().unwrap();
            assert_eq!(c.name(), *n);
            let _ = c.rgb(0.37);
        }
        assert!("jet".parse::<Colormap>().is_err());
        assert_eq!(Colormap::RDBU.rgb(0.5), (247, 247, 247));
    }
}
