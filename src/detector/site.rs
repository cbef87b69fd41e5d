//! The interferometers H1, L1 and V1 as LAL defines them (`lalCachedDetectors`).
//!
//! Geometry from LAL's lal/lib/tools/LALDetectors.h (after LIGO-T980044, Althouse et al.,
//! "Determination of Global and Local Coordinate Axes for the LIGO Sites", and the frame
//! specification LIGO-T970130): vertex latitude and longitude (REAL8), arm altitudes, azimuths
//! and midpoints (REAL4 in `LALFrDetector`, so stored here as `f32`), the vertex location in
//! Earth-fixed Cartesian metres, and the unit vectors of the arms. The response tensor is
//! built as LAL's `LAL_DETECTOR_RESPONSE_IFODIFF` macro builds it (lal/lib/tools/CreateDetector.c),
//! D = ½(x̂x̂ − ŷŷ), in double precision and then stored as REAL4.

use std::fmt;
use std::str::FromStr;

use crate::error::DetectorError;

/// The detectors this module knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum DetectorName {
    /// LIGO Hanford 4 km (LAL's `LHO_4k`).
    H1,
    /// LIGO Livingston 4 km (LAL's `LLO_4k`).
    L1,
    /// Virgo 3 km (LAL's `VIRGO`).
    V1,
}

impl DetectorName {
    /// All known detectors.
    pub const ALL: [DetectorName; 3] = [DetectorName::H1, DetectorName::L1, DetectorName::V1];
    /// The accepted names, for error messages.
    pub const ACCEPTED: &'static str = "H1, L1, V1";

    /// The two-character prefix ("H1", "L1", "V1").
    pub fn prefix(self) -> &'static str {
        match self {
            DetectorName::H1 => "H1",
            DetectorName::L1 => "L1",
            DetectorName::V1 => "V1",
        }
    }

    /// The detector's geometry.
    pub fn detector(self) -> Detector {
        Detector::new(self)
    }
}

impl fmt::Display for DetectorName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.prefix())
    }
}

impl FromStr for DetectorName {
    type Err = DetectorError;

    /// "H1", "L1" or "V1" (exactly; case-sensitive as LAL's prefixes are).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "H1" => Ok(DetectorName::H1),
            "L1" => Ok(DetectorName::L1),
            "V1" => Ok(DetectorName::V1),
            _ => Err(DetectorError::UnknownDetector { name: s.to_string(), accepted: DetectorName::ACCEPTED }),
        }
    }
}

/// The geometry of one interferometer, with LAL's field types.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detector {
    pub name: DetectorName,
    /// Vertex location in Earth-fixed Cartesian coordinates, metres.
    pub location_m: [f64; 3],
    /// Response tensor D = ½(x̂x̂ − ŷŷ) (REAL4, as LAL stores it).
    pub response: [[f32; 3]; 3],
    /// Vertex longitude in rad (east positive).
    pub vertex_longitude_rad: f64,
    /// Vertex (geodetic) latitude in rad.
    pub vertex_latitude_rad: f64,
    /// Vertex elevation above the WGS-84 ellipsoid in m.
    pub vertex_elevation_m: f32,
    /// Altitude of the x arm in rad (angle above the local horizontal).
    pub x_arm_altitude_rad: f32,
    /// Azimuth of the x arm in rad (east of north).
    pub x_arm_azimuth_rad: f32,
    pub y_arm_altitude_rad: f32,
    pub y_arm_azimuth_rad: f32,
    /// Distance from the vertex to the midpoint of the x arm in m.
    pub x_arm_midpoint_m: f32,
    pub y_arm_midpoint_m: f32,
}

struct Constants {
    longitude_rad: f64,
    latitude_rad: f64,
    elevation_m: f64,
    x_azimuth_rad: f64,
    y_azimuth_rad: f64,
    x_altitude_rad: f64,
    y_altitude_rad: f64,
    x_midpoint_m: f64,
    y_midpoint_m: f64,
    location_m: [f64; 3],
    x_arm: [f64; 3],
    y_arm: [f64; 3],
}

/// LALDetectors.h, `LAL_LHO_4K_*`.
const LHO_4K: Constants = Constants {
    longitude_rad: -2.08405676917,
    latitude_rad: 0.81079526383,
    elevation_m: 142.554,
    x_azimuth_rad: 5.65487724844,
    y_azimuth_rad: 4.08408092164,
    x_altitude_rad: -0.00061950000,
    y_altitude_rad: 0.00001250000,
    x_midpoint_m: 1997.54200000000,
    y_midpoint_m: 1997.52200000000,
    location_m: [-2.16141492636e+06, -3.83469517889e+06, 4.60035022664e+06],
    x_arm: [-0.22389266154, 0.79983062746, 0.55690487831],
    y_arm: [-0.91397818574, 0.02609403989, -0.40492342125],
};

/// LALDetectors.h, `LAL_LLO_4K_*`.
const LLO_4K: Constants = Constants {
    longitude_rad: -1.58430937078,
    latitude_rad: 0.53342313506,
    elevation_m: -6.574,
    x_azimuth_rad: 4.40317772346,
    y_azimuth_rad: 2.83238139666,
    x_altitude_rad: -0.00031210000,
    y_altitude_rad: -0.00061070000,
    x_midpoint_m: 1997.57500000000,
    y_midpoint_m: 1997.57500000000,
    location_m: [-7.42760447238e+04, -5.49628371971e+06, 3.22425701744e+06],
    x_arm: [-0.95457412153, -0.14158077340, -0.26218911324],
    y_arm: [0.29774156894, -0.48791033647, -0.82054461286],
};

/// LALDetectors.h, `LAL_VIRGO_*`.
const VIRGO: Constants = Constants {
    longitude_rad: 0.18333805213,
    latitude_rad: 0.76151183984,
    elevation_m: 51.884,
    x_azimuth_rad: 0.33916285222,
    y_azimuth_rad: 5.05155183261,
    x_altitude_rad: 0.0,
    y_altitude_rad: 0.0,
    x_midpoint_m: 1500.0,
    y_midpoint_m: 1500.0,
    location_m: [4.54637409900e+06, 8.42989697626e+05, 4.37857696241e+06],
    x_arm: [-0.70045821479, 0.20848948619, 0.68256166277],
    y_arm: [-0.05379255368, -0.96908180549, 0.24080451708],
};

impl Detector {
    /// The detector as in `lalCachedDetectors` (an `LALDETECTORTYPE_IFODIFF` interferometer).
    pub fn new(name: DetectorName) -> Self {
        let c = match name {
            DetectorName::H1 => &LHO_4K,
            DetectorName::L1 => &LLO_4K,
            DetectorName::V1 => &VIRGO,
        };
        let mut response = [[0.0f32; 3]; 3];
        for (i, row) in response.iter_mut().enumerate() {
            for (j, d) in row.iter_mut().enumerate() {
                *d = (0.5 * (c.x_arm[i] * c.x_arm[j] - c.y_arm[i] * c.y_arm[j])) as f32;
            }
        }
        Self {
            name,
            location_m: c.location_m,
            response,
            vertex_longitude_rad: c.longitude_rad,
            vertex_latitude_rad: c.latitude_rad,
            vertex_elevation_m: c.elevation_m as f32,
            x_arm_altitude_rad: c.x_altitude_rad as f32,
            x_arm_azimuth_rad: c.x_azimuth_rad as f32,
            y_arm_altitude_rad: c.y_altitude_rad as f32,
            y_arm_azimuth_rad: c.y_azimuth_rad as f32,
            x_arm_midpoint_m: c.x_midpoint_m as f32,
            y_arm_midpoint_m: c.y_midpoint_m as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_names_list_the_accepted_ones() {
        for d in DetectorName::ALL {
            assert_eq!(d.prefix().parse::<DetectorName>().unwrap(), d);
        }
        let e = "K1".parse::<DetectorName>().unwrap_err();
        assert_eq!(e.to_string(), "unknown detector 'K1' (accepted: H1, L1, V1)");
    }

    #[test]
    fn response_is_symmetric_and_traceless() {
        for d in DetectorName::ALL {
            let r = d.detector().response;
            let tr = r[0][0] + r[1][1] + r[2][2];
            assert!(tr.abs() < 1e-6, "{d}: trace {tr}");
            assert_eq!(r[0][1], r[1][0]);
        }
    }
}
