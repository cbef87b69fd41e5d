//! PyCBC-style HDF5 injection files (cargo feature `hdf5`): the layout `pycbc_create_injections`
//! writes (`pycbc.inject.InjectionSet.write`), which — unlike LIGO_LW XML — has room for
//! eccentricity.
//!
//! **Layout**: one dataset per parameter at the root, one value per injection; root attributes
//! `injtype = "cbc"`, `static_args` (the names of the parameters common to every injection) and one
//! attribute per static argument. PyCBC reads a parameter from a dataset or, for a static argument,
//! from the attribute of that name.
//!
//! **Written**: datasets `mass1`, `mass2` (M☉), `spin1z`, `spin2z` (0: the signals are
//! non-spinning), `eccentricity` (e₀ at `f_ecc`), `mean_per_ano` (rad), `coa_phase`, `inclination`,
//! `polarization` (rad), `distance` (Mpc; the fitting factor does not depend on it), `tc` (0 s:
//! PyCBC requires it) and, when some injection has a sky position, fitfactor's detector-frame
//! angles `theta_det`, `phi_det` (rad; NaN for an optimally oriented injection); static arguments
//! `approximant`, `f_lower`, `f_ecc` (Hz) and, when the set has one, `f_ref`. The root
//! attribute `fitfactor_injections` holds the set's metadata as JSON (how it was made), so that
//! reading the file back gives the identical set.
//!
//! **Read**: that layout as fitfactor, PyCBC or h5py writes it — floats of any width, strings fixed
//! or variable length, each parameter a dataset or a static attribute. Required: `mass1`, `mass2`;
//! optional with default 0: `eccentricity`, `mean_per_ano` (or `mean_anomaly`), `coa_phase`,
//! `inclination`, `polarization`; `f_ecc` defaults to 14 Hz, `f_lower` to 15 Hz, `approximant` to
//! ax. Refused, with the reason: non-zero `spin1z`/`spin2z` (the injections are non-spinning) and a
//! sky position given only as `ra`/`dec` (F₊, F× would need a detector and a GPS time, which
//! fitfactor does not model: give `theta_det`/`phi_det` or leave the sky out for optimal
//! orientation).

use std::path::Path;

use h5::types::VarLenUnicode;
use hdf5_metno as h5;

use super::{Injection, InjectionBuilder, InjectionMeta, InjectionSet};
use crate::error::FormatError;
use crate::waveform::params::{BinaryParams, DEFAULT_F_ECC_HZ, DEFAULT_F_LOWER_HZ};

/// Root attribute with fitfactor's metadata (JSON of [`InjectionMeta`]).
pub const METADATA_ATTR: &str = "fitfactor_injections";

fn invalid(path: &Path, message: impl std::fmt::Display) -> FormatError {
    FormatError::Invalid { path: path.display().to_string(), message: message.to_string() }
}

fn vlen(s: &str, path: &Path) -> Result<VarLenUnicode, FormatError> {
    crate::io::hdf5::vlen(s).map_err(|m| invalid(path, m))
}

/// Write `set` in PyCBC's injection layout (replacing the file: written beside it and renamed).
pub fn write(set: &InjectionSet, path: &Path) -> Result<(), FormatError> {
    let tmp = crate::io::output::temporary_path(path);
    write_to(set, &tmp).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })?;
    crate::io::output::commit_temporary(&tmp, path)
}

fn write_to(set: &InjectionSet, path: &Path) -> Result<(), FormatError> {
    let e = |x: h5::Error| invalid(path, x);
    let f = h5::File::create(path).map_err(e)?;
    let inj = &set.injections;
    let n = inj.len();
    let col = |g: fn(&Injection) -> f64| inj.iter().map(g).collect::<Vec<f64>>();
    let mut columns = vec![
        ("mass1", col(|i| i.mass1)),
        ("mass2", col(|i| i.mass2)),
        ("spin1z", vec![0.0; n]),
        ("spin2z", vec![0.0; n]),
        ("eccentricity", col(|i| i.eccentricity)),
        ("mean_per_ano", col(|i| i.mean_per_ano)),
        ("coa_phase", col(|i| i.coa_phase)),
        ("inclination", col(|i| i.inclination)),
        ("polarization", col(|i| i.polarization)),
        // PyCBC needs a distance and a tc for every row: the defaults where an injection has none
        ("distance", col(|i| i.distance.unwrap_or(BinaryParams::new(1.0, 1.0).distance))),
        ("tc", col(|i| i.tc.unwrap_or(0.0))),
    ];
    if inj.iter().any(|i| i.ra.is_some()) {
        columns.push(("ra", col(|i| i.ra.unwrap_or(f64::NAN))));
        columns.push(("dec", col(|i| i.dec.unwrap_or(f64::NAN))));
    }
    if inj.iter().any(|i| i.theta_det.is_some() || i.phi_det.is_some()) {
        columns.push(("theta_det", col(|i| i.theta_det.unwrap_or(f64::NAN))));
        columns.push(("phi_det", col(|i| i.phi_det.unwrap_or(f64::NAN))));
    }
    for (name, data) in &columns {
        f.new_dataset_builder().with_data(data).create(*name).map_err(e)?;
    }
    let scalar_str = |name: &str, value: &str| -> Result<(), FormatError> {
        let a = f.new_attr_builder().empty::<VarLenUnicode>().create(name).map_err(e)?;
        a.write_scalar(&vlen(value, path)?).map_err(e)
    };
    let scalar_f64 = |name: &str, value: f64| -> Result<(), FormatError> {
        let a = f.new_attr_builder().empty::<f64>().create(name).map_err(e)?;
        a.write_scalar(&value).map_err(e)
    };
    scalar_str("injtype", "cbc")?;
    // f_ref only when the set has one: PyCBC then generates the signals as `fitfactor strain` does
    // (with none, PyCBC's default f_ref = 0, the phase at the last sample)
    let mut statics = vec!["approximant", "f_lower", "f_ecc"];
    if set.meta.f_ref_hz.is_some() {
        statics.push("f_ref");
    }
    let names: Vec<VarLenUnicode> = statics.iter().map(|s| vlen(s, path)).collect::<Result<_, _>>()?;
    f.new_attr_builder().with_data(&names).create("static_args").map_err(e)?;
    scalar_str("approximant", &set.meta.approximant)?;
    scalar_f64("f_lower", set.meta.f_lower_hz)?;
    if let Some(f_ref) = set.meta.f_ref_hz {
        scalar_f64("f_ref", f_ref)?;
    }
    scalar_f64("f_ecc", set.meta.f_ecc_hz)?;
    let json = serde_json::to_string(&set.meta).map_err(|x| invalid(path, x))?;
    scalar_str(METADATA_ATTR, &json)?;
    f.close().map_err(e)
}

fn read_strings(c: &h5::Container, path: &Path, what: &str) -> Result<Vec<String>, FormatError> {
    crate::io::hdf5::read_strings(c, what).map_err(|m| invalid(path, m))
}

/// One parameter: its dataset (n values), or a static attribute (repeated), or `None`.
struct Source<'a> {
    file: &'a h5::File,
    path: &'a Path,
    attrs: Vec<String>,
    statics: Vec<String>,
}

impl Source<'_> {
    fn container(&self, name: &str) -> Result<Option<h5::Container>, FormatError> {
        let e = |x: h5::Error| invalid(self.path, format!("{name}: {x}"));
        if self.file.link_exists(name) {
            let ds = self.file.dataset(name).map_err(e)?;
            return Ok(Some((*ds).clone()));
        }
        // a static argument (PyCBC), or any root attribute of that name
        if self.statics.iter().any(|s| s == name) || self.attrs.iter().any(|a| a == name) {
            let a = self.file.attr(name).map_err(e)?;
            return Ok(Some((*a).clone()));
        }
        Ok(None)
    }

    fn floats(&self, name: &str, n: Option<usize>) -> Result<Option<Vec<f64>>, FormatError> {
        let Some(c) = self.container(name)? else { return Ok(None) };
        let mut v: Vec<f64> = c.read_raw::<f64>().map_err(|x| invalid(self.path, format!("{name}: {x}")))?;
        if let Some(n) = n {
            if v.len() == 1 && n != 1 {
                v = vec![v[0]; n]; // a static value
            }
            if v.len() != n {
                return Err(invalid(self.path, format!("{name} has {} values, mass1 has {n}", v.len())));
            }
        }
        Ok(Some(v))
    }

    /// One value common to every injection (a static argument, or a constant dataset).
    fn common_float(&self, name: &str) -> Result<Option<f64>, FormatError> {
        let Some(v) = self.floats(name, None)? else { return Ok(None) };
        match v.first() {
            Some(&x) if v.iter().all(|&y| y == x) && x.is_finite() => Ok(Some(x)),
            Some(_) => Err(invalid(self.path, format!("{name} must be one finite value for the whole set"))),
            None => Ok(None),
        }
    }

    fn common_string(&self, name: &str) -> Result<Option<String>, FormatError> {
        let Some(c) = self.container(name)? else { return Ok(None) };
        let v = read_strings(&c, self.path, name)?;
        match v.first() {
            Some(x) if v.iter().all(|y| y == x) => Ok(Some(x.clone())),
            Some(_) => Err(invalid(self.path, format!("{name} differs between injections; one set has one {name}"))),
            None => Ok(None),
        }
    }
}

/// Read a PyCBC-style HDF5 injection file.
pub fn read(path: &Path) -> Result<InjectionSet, FormatError> {
    read_noting(path).map(|(set, _)| set)
}

/// Read a PyCBC-style HDF5 injection file, with notes on how it was read (an f_ecc taken from
/// PyCBC's f_ref).
pub fn read_noting(path: &Path) -> Result<(InjectionSet, Vec<String>), FormatError> {
    let mut notes = Vec::new();
    let file = h5::File::open(path).map_err(|x| invalid(path, format!("not a readable HDF5 file: {x}")))?;
    let attrs = file.attr_names().map_err(|x| invalid(path, x))?;
    let mut src = Source { file: &file, path, attrs, statics: Vec::new() };
    if src.attrs.iter().any(|a| a == "static_args") {
        let a = file.attr("static_args").map_err(|x| invalid(path, x))?;
        src.statics = read_strings(&a, path, "static_args")?;
    }
    let mass1 = src.floats("mass1", None)?.ok_or_else(|| invalid(path, "no mass1 dataset"))?;
    let n = mass1.len();
    let need = |name: &str| -> Result<Vec<f64>, FormatError> {
        src.floats(name, Some(n))?.ok_or_else(|| invalid(path, format!("no {name} dataset")))
    };
    let or_zero =
        |name: &str| -> Result<Vec<f64>, FormatError> { Ok(src.floats(name, Some(n))?.unwrap_or(vec![0.0; n])) };
    let mass2 = need("mass2")?;
    for s in ["spin1z", "spin2z", "spin1x", "spin1y", "spin2x", "spin2y"] {
        if let Some(i) = or_zero(s)?.iter().position(|&x| x != 0.0) {
            return Err(invalid(path, format!("injection {i}: {s} ≠ 0; fitfactor's injections are non-spinning")));
        }
    }
    let eccentricity = or_zero("eccentricity")?;
    let mean_per_ano = match src.floats("mean_per_ano", Some(n))? {
        Some(v) => v,
        None => or_zero("mean_anomaly")?,
    };
    let coa_phase = or_zero("coa_phase")?;
    let inclination = or_zero("inclination")?;
    let polarization = or_zero("polarization")?;
    let theta = src.floats("theta_det", Some(n))?;
    let phi = src.floats("phi_det", Some(n))?;
    if theta.is_some() != phi.is_some() {
        return Err(invalid(path, "theta_det and phi_det go together"));
    }
    let ra = src.floats("ra", Some(n))?;
    let dec = src.floats("dec", Some(n))?;
    if ra.is_some() != dec.is_some() {
        return Err(invalid(path, "ra and dec go together"));
    }
    if ra.is_some() && theta.is_some() {
        return Err(invalid(path, "the sky position is given twice (ra/dec and theta_det/phi_det): give one"));
    }
    let tc = src.floats("tc", Some(n))?;
    let distance = src.floats("distance", Some(n))?;
    let meta_json = if src.attrs.iter().any(|a| a == METADATA_ATTR) {
        let a = file.attr(METADATA_ATTR).map_err(|x| invalid(path, x))?;
        let s: VarLenUnicode = a.read_scalar().map_err(|x| invalid(path, format!("{METADATA_ATTR}: {x}")))?;
        Some(
            serde_json::from_str::<InjectionMeta>(s.as_str())
                .map_err(|x| invalid(path, format!("{METADATA_ATTR}: {x}")))?,
        )
    } else {
        None
    };
    let f_ref_hz = src.common_float("f_ref")?;
    let f_ecc_hz = match (src.common_float("f_ecc")?, f_ref_hz) {
        (Some(f), _) => f,
        (None, Some(f)) if f > 0.0 => {
            notes.push(format!(
                "{}: no f_ecc; the eccentricity and mean anomaly are taken at PyCBC's f_ref = {f} Hz",
                path.display()
            ));
            f
        }
        _ => DEFAULT_F_ECC_HZ,
    };
    let mut meta = InjectionMeta::new(
        &src.common_string("approximant")?.unwrap_or_else(|| "ax".into()),
        src.common_float("f_lower")?.unwrap_or(DEFAULT_F_LOWER_HZ),
        f_ecc_hz,
        meta_json
            .as_ref()
            .map(|m| m.builder.clone())
            .unwrap_or_else(|| InjectionBuilder::Imported { source: path.display().to_string() }),
    );
    // fitfactor's own files say in their metadata whether the set has an f_ref (files written
    // before it could store f_lower there as the attribute); foreign files by the attribute
    meta.f_ref_hz = match &meta_json {
        Some(m) => m.f_ref_hz,
        None => f_ref_hz,
    };
    meta.detectors = meta_json.as_ref().map(|m| m.detectors.clone()).unwrap_or_default();
    if let Some(m) = &meta_json {
        if (m.approximant.as_str(), m.f_lower_hz, m.f_ecc_hz)
            != (meta.approximant.as_str(), meta.f_lower_hz, meta.f_ecc_hz)
        {
            return Err(invalid(path, format!("{METADATA_ATTR} disagrees with the static arguments")));
        }
    }
    let mut injections = Vec::with_capacity(n);
    for i in 0..n {
        let opt = |v: &Option<Vec<f64>>| v.as_ref().and_then(|v| if v[i].is_nan() { None } else { Some(v[i]) });
        let inj = Injection {
            mass1: mass1[i],
            mass2: mass2[i],
            eccentricity: eccentricity[i],
            mean_per_ano: mean_per_ano[i],
            coa_phase: coa_phase[i],
            inclination: inclination[i],
            polarization: polarization[i],
            theta_det: opt(&theta),
            phi_det: opt(&phi),
            ra: opt(&ra),
            dec: opt(&dec),
            // PyCBC requires tc and distance in every file: kept only where they mean something
            // (with a sky position), so files without one read as the sets they were written from
            tc: opt(&tc).filter(|_| opt(&ra).is_some()),
            distance: opt(&distance).filter(|_| opt(&ra).is_some()),
        };
        let values = [inj.mass1, inj.mass2, inj.eccentricity, inj.mean_per_ano, inj.coa_phase, inj.inclination];
        if values.iter().chain([&inj.polarization]).any(|x| !x.is_finite()) {
            return Err(invalid(path, format!("injection {i}: a parameter is not finite")));
        }
        if inj.theta_det.is_some() != inj.phi_det.is_some() {
            return Err(invalid(path, format!("injection {i}: theta_det and phi_det go together")));
        }
        injections.push(inj);
    }
    Ok((InjectionSet { meta, injections }, notes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::injection::RandomSpec;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("ff-inj-hdf5-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn round_trip_is_identical() {
        let spec = RandomSpec {
            n: 25,
            mass1_min: 5.0,
            mass1_max: 30.0,
            mass2_min: 5.0,
            mass2_max: 30.0,
            uniform_in_mtotal_q: false,
            mtotal_min: 0.0,
            mtotal_max: 1e9,
            q_max: 1e9,
            eccentricity_min: 0.0,
            eccentricity_max: 0.2,
            random_mean_anomaly: true,
            random_orientation: true,
        };
        let mut set = InjectionSet::random(&spec, 3, 15.0, 14.0).unwrap();
        set.injections[4].theta_det = None; // a mix of sky positions and optimal orientation
        set.injections[4].phi_det = None;
        let p = dir().join("random.hdf");
        write(&set, &p).unwrap();
        assert_eq!(read(&p).unwrap(), set);
        assert_eq!(InjectionSet::read(&p).unwrap(), set, "InjectionSet::read picks HDF5 by extension");

        let grid = InjectionSet::grid(&[10.0, 20.0], &[10.0], &[0.0, 0.1], 20.0, 12.0);
        let p = dir().join("grid.h5");
        grid.write_hdf5(&p).unwrap();
        let back = InjectionSet::read(&p).unwrap();
        assert_eq!(back, grid);
        assert!(back.injections.iter().all(|i| i.theta_det.is_none()));
    }

    #[test]
    fn spins_are_refused_and_ra_dec_read() {
        let set = InjectionSet::grid(&[10.0], &[10.0], &[0.1], 15.0, 14.0);
        let p = dir().join("refuse.hdf");
        write(&set, &p).unwrap();
        {
            let f = h5::File::open_rw(&p).unwrap();
            f.unlink("spin1z").unwrap();
            f.new_dataset_builder().with_data(&[0.3f64]).create("spin1z").unwrap();
        }
        assert!(read(&p).unwrap_err().to_string().contains("non-spinning"));
        write(&set, &p).unwrap();
        {
            let f = h5::File::open_rw(&p).unwrap();
            f.new_dataset_builder().with_data(&[1.0f64]).create("ra").unwrap();
            f.new_dataset_builder().with_data(&[0.5f64]).create("dec").unwrap();
        }
        let back = read(&p).unwrap();
        let i = &back.injections[0];
        assert_eq!((i.ra, i.dec, i.tc), (Some(1.0), Some(0.5), Some(0.0)));
        back.validate().unwrap();
        {
            let f = h5::File::open_rw(&p).unwrap();
            f.new_dataset_builder().with_data(&[0.2f64]).create("theta_det").unwrap();
            f.new_dataset_builder().with_data(&[0.1f64]).create("phi_det").unwrap();
        }
        assert!(read(&p).unwrap_err().to_string().contains("given twice"));
    }

    /// A foreign file without f_ecc: the eccentricity is taken at PyCBC's f_ref, and the reader
    /// says so.
    #[test]
    fn f_ref_stands_in_for_a_missing_f_ecc() {
        let p = dir().join("fref.hdf");
        {
            let f = h5::File::create(&p).unwrap();
            f.new_dataset_builder().with_data(&[12.0f64]).create("mass1").unwrap();
            f.new_dataset_builder().with_data(&[10.0f64]).create("mass2").unwrap();
            f.new_dataset_builder().with_data(&[0.1f64]).create("eccentricity").unwrap();
            let a = f.new_attr_builder().empty::<f64>().create("f_ref").unwrap();
            a.write_scalar(&20.0f64).unwrap();
        }
        let (set, notes) = read_noting(&p).unwrap();
        assert_eq!((set.meta.f_ecc_hz, set.meta.f_ref_hz), (20.0, Some(20.0)));
        assert_eq!(notes.len(), 1);
        assert!(notes[0].contains("f_ref = 20"), "{notes:?}");
    }
}
