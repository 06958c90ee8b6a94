//! `motus c3d FILE.c3d`: markers, analogs and force-platform ground reactions to the files
//! OpenSim's tools read.

use anyhow::{bail, Result};
use clap::Args;
use motus_io::c3d::{ground_reactions, read_c3d};
use motus_io::table::write_table;
use std::path::PathBuf;

/// Arguments of `motus c3d`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus c3d walk.c3d --markers walk.trc --forces walk_grf.mot\n\n\
OUTPUT:\n  --markers  .trc (m) or .sto/.csv: NAME.x NAME.y NAME.z per marker, NaN where invalid\n  --analogs  .sto/.csv: every analog channel in its ANALOG:UNITS\n  --forces   .mot: per platform N (from 1) N_ground_force_vx/vy/vz (N), N_ground_force_px/py/pz\n             (centre of pressure, m), N_ground_torque_x/y/z (free moment, N·m), lab frame, at the\n             analog rate: the columns an OpenSim ExternalLoads file names")]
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
}

/// Runs `motus c3d`.
pub fn run(args: C3dArgs) -> Result<()> {
    let data = read_c3d(&args.file)?;
    println!(
        "{}: {} markers x {} frames, {} analog channels x {} samples, {} force platforms",
        args.file.display(),
        data.markers.markers().len(),
        data.markers.nrows(),
        data.analogs.ncols(),
        data.analogs.nrows(),
        data.force_platforms.len()
    );
    let forces = match &args.forces {
        Some(_) if data.force_platforms.is_empty() => bail!("{}: no force platforms", args.file.display()),
        Some(_) => Some(ground_reactions(&data, &args.file, args.min_vertical_force)?),
        None => None,
    };
    for (path, table) in [(&args.markers, Some(&data.markers)), (&args.analogs, Some(&data.analogs)), (&args.forces, forces.as_ref())] {
        if let (Some(path), Some(table)) = (path, table) {
            write_table(table, path)?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
