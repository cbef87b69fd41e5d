//! Antenna response and geometric delay of a detector for a source at (α, δ, ψ).
//!
//! Anderson, Brady, Creighton & Flanagan, PRD 63, 042003 (2001), App. B, as LAL implements it:
//! with the Greenwich hour angle h = GMST − α, the wave-frame axes (Eqs. B4, B5)
//!
//! X = (−cosψ sin h − sinψ cos h sinδ, −cosψ cos h + sinψ sin h sinδ, sinψ cosδ),
//! Y = ( sinψ sin h − cosψ cos h sinδ,  sinψ cos h + cosψ sin h sinδ, cosψ cosδ),
//!
//! and F₊ = Xᵀ D X − Yᵀ D Y, F× = Xᵀ D Y + Yᵀ D X (Eq. B7) with the response tensor D
//! (`XLALComputeDetAMResponse`, lal/lib/tools/DetResponse.c). The arm-by-arm form
//! (`XLALComputeDetAMResponseParts`) uses D_x = ½ûû and D_y = −½v̂v̂ from the arm directions
//! û, v̂ built from the arms' altitude and azimuth at the vertex. The delay from the Earth's
//! centre (`XLALTimeDelayFromEarthCenter`, lal/lib/date/TimeDelay.c) is
//! τ = −n̂·r/c, n̂ = (cosδ cos h, −cosδ sin h, sinδ) the direction to the source and r the
//! vertex: positive when the wavefront reaches the detector after the geocentre.

use crate::constants::C_SI;
use crate::error::DetectorError;

use super::gps::GpsTime;
use super::sidereal::greenwich_mean_sidereal_time_rad;
use super::site::Detector;
use super::AntennaPattern;

/// Wave-frame axes X, Y (ABCF Eqs. B4, B5) and the propagation direction Z = −n̂.
fn wave_frame(ra_rad: f64, dec_rad: f64, polarization_rad: f64, gmst_rad: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let gha = gmst_rad - ra_rad;
    let (cosgha, singha) = (gha.cos(), gha.sin());
    let (cosdec, sindec) = (dec_rad.cos(), dec_rad.sin());
    let (cospsi, sinpsi) = (polarization_rad.cos(), polarization_rad.sin());
    let x = [-cospsi * singha - sinpsi * cosgha * sindec, -cospsi * cosgha + sinpsi * singha * sindec, sinpsi * cosdec];
    let y = [sinpsi * singha - cospsi * cosgha * sindec, sinpsi * cosgha + cospsi * singha * sindec, cospsi * cosdec];
    let z = [-cosgha * cosdec, singha * cosdec, -sindec];
    (x, y, z)
}

/// F₊, F× of response tensor `d` for a source at right ascension `ra_rad`, declination
/// `dec_rad`, polarisation angle `polarization_rad`, at sidereal time `gmst_rad`
/// (`XLALComputeDetAMResponse`).
pub fn antenna_response_tensor(
    d: &[[f32; 3]; 3],
    ra_rad: f64,
    dec_rad: f64,
    polarization_rad: f64,
    gmst_rad: f64,
) -> AntennaPattern {
    let (x, y, _) = wave_frame(ra_rad, dec_rad, polarization_rad, gmst_rad);
    let (mut fp, mut fc) = (0.0, 0.0);
    for i in 0..3 {
        let di = [d[i][0] as f64, d[i][1] as f64, d[i][2] as f64];
        let dx = di[0] * x[0] + di[1] * x[1] + di[2] * x[2];
        let dy = di[0] * y[0] + di[1] * y[1] + di[2] * y[2];
        fp += x[i] * dx - y[i] * dy;
        fc += x[i] * dy + y[i] * dx;
    }
    AntennaPattern { f_plus: fp, f_cross: fc }
}

impl Detector {
    /// F₊, F× at sidereal time `gmst_rad` (`XLALComputeDetAMResponse` with the cached REAL4
    /// response tensor; what PyCBC's `Detector.antenna_pattern` returns).
    pub fn antenna_response(&self, ra_rad: f64, dec_rad: f64, polarization_rad: f64, gmst_rad: f64) -> AntennaPattern {
        antenna_response_tensor(&self.response, ra_rad, dec_rad, polarization_rad, gmst_rad)
    }

    /// F₊, F× at GPS time `t` (GMST from [`greenwich_mean_sidereal_time_rad`]).
    pub fn antenna_response_at(
        &self,
        ra_rad: f64,
        dec_rad: f64,
        polarization_rad: f64,
        t: GpsTime,
    ) -> Result<AntennaPattern, DetectorError> {
        Ok(self.antenna_response(ra_rad, dec_rad, polarization_rad, greenwich_mean_sidereal_time_rad(t)?))
    }

    /// The arm-by-arm response (`XLALComputeDetAMResponseParts`, interferometer in differential
    /// mode): the summed arm length, the direction cosines of the propagation direction with
    /// each arm, and each arm's F₊, F× (the y arm's with the minus sign of the difference).
    pub fn response_parts(&self, ra_rad: f64, dec_rad: f64, polarization_rad: f64, gmst_rad: f64) -> ResponseParts {
        let (x, y, z) = wave_frame(ra_rad, dec_rad, polarization_rad, gmst_rad);
        let lat = self.vertex_latitude_rad;
        let lon = self.vertex_longitude_rad;
        let u = arm_direction(self.x_arm_altitude_rad as f64, self.x_arm_azimuth_rad as f64, lat, lon);
        let v = arm_direction(self.y_arm_altitude_rad as f64, self.y_arm_azimuth_rad as f64, lat, lon);
        let (mut x_cos, mut y_cos) = (0.0, 0.0);
        for i in 0..3 {
            x_cos += u[i] * z[i];
            y_cos += v[i] * z[i];
        }
        let mut du = [[0.0; 3]; 3];
        let mut dv = [[0.0; 3]; 3];
        for i in 0..3 {
            du[i][i] = 0.5 * u[i] * u[i];
            dv[i][i] = 0.5 * v[i] * v[i];
            for j in i + 1..3 {
                du[i][j] = 0.5 * u[i] * u[j];
                du[j][i] = du[i][j];
                dv[i][j] = 0.5 * v[i] * v[j];
                dv[j][i] = dv[i][j];
            }
        }
        let (mut fxp, mut fxc, mut fyp, mut fyc) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..3 {
            let dux = du[i][0] * x[0] + du[i][1] * x[1] + du[i][2] * x[2];
            let duy = du[i][0] * y[0] + du[i][1] * y[1] + du[i][2] * y[2];
            let dvx = dv[i][0] * x[0] + dv[i][1] * x[1] + dv[i][2] * x[2];
            let dvy = dv[i][0] * y[0] + dv[i][1] * y[1] + dv[i][2] * y[2];
            fxp += x[i] * dux - y[i] * duy;
            fxc += x[i] * duy + y[i] * dux;
            fyp += x[i] * dvx - y[i] * dvy;
            fyc += x[i] * dvy + y[i] * dvx;
        }
        ResponseParts {
            // REAL4 + REAL4 in LAL: the sum is rounded to single precision
            arm_length_m: (self.x_arm_midpoint_m + self.y_arm_midpoint_m) as f64,
            x_arm_cos: x_cos,
            y_arm_cos: y_cos,
            x_arm: AntennaPattern { f_plus: fxp, f_cross: fxc },
            y_arm: AntennaPattern { f_plus: -fyp, f_cross: -fyc },
        }
    }

    /// Arrival time at the detector minus arrival time at the Earth's centre, in s
    /// (`XLALTimeDelayFromEarthCenter`).
    pub fn time_delay_from_earth_center_s(&self, ra_rad: f64, dec_rad: f64, t: GpsTime) -> Result<f64, DetectorError> {
        time_delay_from_earth_center_s(&self.location_m, ra_rad, dec_rad, t)
    }
}

/// The output of [`Detector::response_parts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseParts {
    /// x-arm midpoint + y-arm midpoint distance, m (LAL's `armlen`: the mean arm length).
    pub arm_length_m: f64,
    /// Cosine between the propagation direction and the x arm.
    pub x_arm_cos: f64,
    /// Cosine between the propagation direction and the y arm.
    pub y_arm_cos: f64,
    /// F₊, F× of the x arm alone.
    pub x_arm: AntennaPattern,
    /// F₊, F× of the y arm alone, sign-flipped (the x arm minus the y arm is the detector).
    pub y_arm: AntennaPattern,
}

/// Unit vector along an arm in Earth-fixed coordinates from its altitude and azimuth at a vertex
/// of geodetic latitude `lat` and longitude `lon` (LAL's `getarm` in DetResponse.c).
fn arm_direction(alt: f64, azi: f64, lat: f64, lon: f64) -> [f64; 3] {
    let (cosalt, sinalt) = (alt.cos(), alt.sin());
    let (cosazi, sinazi) = (azi.cos(), azi.sin());
    let (coslat, sinlat) = (lat.cos(), lat.sin());
    let (coslon, sinlon) = (lon.cos(), lon.sin());
    let u_north = cosalt * cosazi;
    let u_east = cosalt * sinazi;
    let u_up = sinalt;
    let u_rho = -sinlat * u_north + coslat * u_up;
    [coslon * u_rho - sinlon * u_east, sinlon * u_rho + coslon * u_east, coslat * u_north + sinlat * u_up]
}

/// Arrival time at `location_m` (Earth-fixed, metres) minus arrival time at the geocentre, in s,
/// for a source at (`ra_rad`, `dec_rad`) at GPS time `t` (`XLALTimeDelayFromEarthCenter`).
pub fn time_delay_from_earth_center_s(
    location_m: &[f64; 3],
    ra_rad: f64,
    dec_rad: f64,
    t: GpsTime,
) -> Result<f64, DetectorError> {
    let gha = greenwich_mean_sidereal_time_rad(t)? - ra_rad;
    let ehat = [dec_rad.cos() * gha.cos(), dec_rad.cos() * -gha.sin(), dec_rad.sin()];
    let delta = [0.0 - location_m[0], 0.0 - location_m[1], 0.0 - location_m[2]];
    Ok((ehat[0] * delta[0] + ehat[1] * delta[1] + ehat[2] * delta[2]) / C_SI)
}
