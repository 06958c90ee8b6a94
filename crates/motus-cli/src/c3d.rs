//! `motus c3d FILE.c3d`: markers, analogs and force-platform ground reactions to the files
//! OpenSim's tools read.

use anyhow::{bail, Result};
use clap::Args;
use motus_io::c3d::{ground_reactions, read_c3d, rotate_lab};
use motus_io::table::write_table;
use std::path::PathBuf;

/// Arguments of `motus c3d`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus c3d walk.c3d --markers walk.trc --forces walk_grf.mot\n\n\
OUTPUT:\n  --markers  .trc (m) or .sto/.csv: NAME.x NAME.y NAME.z per marker, NaN where invalid\n  --analogs  .sto/.csv: every analog channel in its ANALOG:UNITS\n  --forces   .mot: per platform N (from 1) N_ground_force_vx/vy/vz (N), N_ground_force_px/py/pz\n             (centre of pressure, m), N_ground_torque_x/y/z (free moment, N·m), lab frame, at the\n             analog rate: the columns an OpenSim ExternalLoads file names\n\n\
  motus c3d walk.c3d --markers walk.trc --forces walk_grf.mot --rotate x:-90   # Z-up lab to OpenSim's Y-up\n\n\
Analog labels are written with '_' for spaces, so that OpenSim's Storage reads them back.")]
pub struct C3dArgs {
    /// The C3D file.
    file: PathBuf,
    /// Write the marker trajectories here.
    #[arg(long)]
    markers: Option<PathBuf>,
    /// Write the analog channels here.
    #[arg(long)]
    analogs: Option<PathBuf>,
    /// Write the force platforms' ground reactions here.
    #[arg(long)]
    forces: Option<PathBuf>,
    /// Below this vertical force (N) the centre of pressure is the plate centre and the free moment zero.
    #[arg(long, default_value_t = 20.0)]
    min_vertical_force: f64,
    /// Rotate markers and ground reactions into another lab frame: rotations about the file's
    /// axes in degrees, applied in order, e.g. `x:-90` turns a Z-up lab into OpenSim's Y-up
    /// (x stays, y becomes the vertical), `x:-90,y:-90` also makes the walking direction x.
    #[arg(long, value_parser = parse_rotation)]
    rotate: Option<Rotation>,
}

/// A lab rotation: `AXIS:DEGREES[,AXIS:DEGREES…]`.
#[derive(Clone, Debug)]
pub struct Rotation(nalgebra::Matrix3<f64>);

fn parse_rotation(text: &str) -> Result<Rotation, String> {
    let mut r = nalgebra::Matrix3::identity();
    for part in text.split(',') {
        let (axis, degrees) = part.trim().split_once(':').ok_or_else(|| format!("'{part}': expected AXIS:DEGREES such as x:-90"))?;
        let axis = match axis.trim() {
            "x" | "X" => nalgebra::Vector3::x_axis(),
            "y" | "Y" => nalgebra::Vector3::y_axis(),
            "z" | "Z" => nalgebra::Vector3::z_axis(),
            other => return Err(format!("'{other}': the axis must be x, y or z")),
        };
        let degrees: f64 = degrees.trim().parse().map_err(|_| format!("'{degrees}': the angle must be a number of degrees"))?;
        if !degrees.is_finite() {
            return Err(format!("'{degrees}': the angle must be finite"));
        }
        r = *nalgebra::Rotation3::from_axis_angle(&axis, degrees.to_radians()).matrix() * r;
    }
    Ok(Rotation(r))
}

/// Runs `motus c3d`.
pub fn run(args: C3dArgs) -> Result<()> {
    let outputs: Vec<&PathBuf> = [&args.markers, &args.analogs, &args.forces].into_iter().flatten().collect();
    for (k, a) in outputs.iter().enumerate() {
        if outputs[..k].contains(a) || **a == args.file {
            bail!("{} is named twice (or is the input): give each output its own file", a.display());
        }
    }
    let mut data = read_c3d(&args.file)?;
    println!(
        "{}: {} markers x {} frames, {} analog channels x {} samples, {} force platforms",
        args.file.display(),
        data.markers.markers().len(),
        data.markers.nrows(),
        data.analogs.ncols(),
        data.analogs.nrows(),
        data.force_platforms.len()
    );
    let mut forces = match &args.forces {
        Some(_) if data.force_platforms.is_empty() => bail!("{}: no force platforms", args.file.display()),
        Some(_) => Some(ground_reactions(&data, &args.file, args.min_vertical_force)?),
        None => None,
    };
    if let Some(Rotation(r)) = &args.rotate {
        rotate_lab(&mut data.markers, r);
        if let Some(f) = &mut forces {
            rotate_lab(f, r);
        }
    }
    for (path, table) in [(&args.markers, Some(&data.markers)), (&args.analogs, Some(&data.analogs)), (&args.forces, forces.as_ref())] {
        if let (Some(path), Some(table)) = (path, table) {
            write_table(table, path)?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
