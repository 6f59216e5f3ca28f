//! Trajectory files read back by readers that are not ours: VTK XML PolyData by the `vtkio`
//! crate, extended XYZ by ASE (Python; `.ci/run` installs it). Each checks the grain count of
//! every frame and the last frame's positions (and velocities, radii) against the run's final
//! state, exactly: the files hold the shortest round-trip form of each number.

use std::path::{Path, PathBuf};
use std::process::Command;

use granular_damper::config::{load_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::run::trajectory::{TrajectoryFiles, TrajectoryFormat, TrajectoryWriter};
use granular_damper::run::{self, RunOutput};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The machine-tool pocket (116 steel grains), one discarded and one measured cycle: ~90 000
/// steps, a second.
fn design() -> Design {
    load_design(
        &root().join("designs/examples/machine-tool.toml"),
        &Overrides {
            cycles_skip: Some(1),
            cycles_avg: Some(1),
            ..Overrides::default()
        },
    )
    .unwrap()
}

/// Runs the design with a trajectory writer every `every` steps into a fresh folder.
fn run_writing(format: TrajectoryFormat, every: u64, name: &str) -> (RunOutput, TrajectoryFiles) {
    let d = design();
    let plan = run::plan_in::<Plane>(&d).unwrap();
    let dir = std::env::temp_dir().join(format!("damper-trajectory-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut w = TrajectoryWriter::new(
        &dir,
        format,
        every,
        plan.steps_per_cycle,
        plan.model.container,
    )
    .unwrap();
    let out = run::run_observed(&plan, None, &mut (), &mut w).unwrap();
    let files = w
        .finish(out.final_scene.as_plane().unwrap(), &plan.model.drive)
        .unwrap();
    (out, files)
}

/// The final state's positions, velocities and radii by grain id.
fn final_by_id(out: &RunOutput) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<f64>) {
    let p = &out.final_scene.as_plane().unwrap().particles;
    let n = p.len();
    let (mut pos, mut vel, mut r) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![0.0; n]);
    for i in 0..n {
        let k = p.id[i] as usize;
        pos[k] = [p.pos[i].x, p.pos[i].y, 0.0];
        vel[k] = [p.vel[i].x, p.vel[i].y, 0.0];
        r[k] = p.radius[i];
    }
    (pos, vel, r)
}

fn f64s(b: vtkio::model::IOBuffer) -> Vec<f64> {
    b.cast_into::<f64>().expect("a numeric array")
}

fn read_vtp(path: &Path) -> vtkio::model::PolyDataPiece {
    let vtk =
        vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("vtkio on {}: {e:?}", path.display()));
    match vtk.data {
        vtkio::model::DataSet::PolyData { mut pieces, .. } => {
            assert_eq!(pieces.len(), 1);
            pieces.remove(0).into_loaded_piece_data(None).unwrap()
        }
        other => panic!("not PolyData: {other:?}"),
    }
}

fn point_array(piece: &vtkio::model::PolyDataPiece, name: &str) -> Vec<f64> {
    for a in &piece.data.point {
        if let vtkio::model::Attribute::DataArray(d) = a {
            if d.name == name {
                return f64s(d.data.clone());
            }
        }
    }
    panic!("no point array {name}")
}

#[test]
fn vtk_files_load_in_vtkio_with_the_final_state() {
    let every = 20_000;
    let (out, files) = run_writing(TrajectoryFormat::Vtk, every, "vtk");
    let n = out.grains;
    assert_eq!(n, 116);
    // Frames at every multiple of `every` and the final state (not a multiple here).
    assert_ne!(out.steps % every, 0);
    assert_eq!(files.frames as u64, out.steps / every + 1);
    // The collection names a grains file and a box file per frame, and they exist.
    let pvd = std::fs::read_to_string(&files.main).unwrap();
    let listed: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert_eq!(listed.len(), 2 * files.frames);
    for f in &listed {
        assert!(files.dir.join(f).is_file(), "{f}");
    }
    let mut grains_files: Vec<&&str> = listed.iter().filter(|f| f.starts_with("grains_")).collect();
    grains_files.sort();
    for f in &grains_files {
        let piece = read_vtp(&files.dir.join(f));
        assert_eq!(f64s(piece.points.clone()).len(), 3 * n, "{f}");
    }
    let last = read_vtp(&files.dir.join(grains_files.last().unwrap()));
    let (pos, vel, radius) = final_by_id(&out);
    let points = f64s(last.points.clone());
    let flat: Vec<f64> = pos.iter().flatten().copied().collect();
    assert_eq!(
        points, flat,
        "positions of the last frame = the final state"
    );
    let v: Vec<f64> = vel.iter().flatten().copied().collect();
    assert_eq!(point_array(&last, "velocity"), v);
    assert_eq!(point_array(&last, "radius"), radius);
    assert_eq!(point_array(&last, "spin").len(), 3 * n);
    // The box: its own file, an outline whose floor spans [x_box, x_box + L] at the final time.
    let outline = read_vtp(&files.dir.join(listed.last().unwrap()));
    let bp = f64s(outline.points.clone());
    let x_box = run::plan_in::<Plane>(&design())
        .unwrap()
        .model
        .drive
        .position(out.final_scene.as_plane().unwrap().time);
    assert_eq!(bp.len(), 12);
    assert!(
        (bp[3] - x_box).abs() < 1e-15 && (bp[6] - (x_box + 0.1)).abs() < 1e-12,
        "{bp:?}"
    );
}

#[test]
fn extended_xyz_loads_in_ase_with_the_final_state() {
    let every = 30_000;
    let (out, files) = run_writing(TrajectoryFormat::Xyz, every, "xyz");
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let res = Command::new(&python)
        .arg(root().join("tests/readers/read_xyz.py"))
        .arg(&files.main)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {python}: {e} (the test needs Python 3 with ASE: pip install ase; .ci/run installs it)"));
    assert!(
        res.status.success(),
        "ASE could not read {} (pip install ase; .ci/run installs it): {}",
        files.main.display(),
        String::from_utf8_lossy(&res.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    let n = out.grains;
    assert_eq!(v["frames"].as_u64().unwrap() as usize, files.frames);
    assert_eq!(files.frames as u64, out.steps / every + 1);
    for g in v["grains"].as_array().unwrap() {
        assert_eq!(g.as_u64().unwrap() as usize, n);
    }
    let (pos, vel, radius) = final_by_id(&out);
    let got = |key: &str| -> Vec<Vec<f64>> {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    // Exact in the file; the JSON hop from Python may cost the last bit (serde_json's default
    // float parser), hence 1e-15 relative.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-300);
    let p = got("positions");
    assert_eq!(p.len(), n);
    for k in 0..n {
        assert!(
            (0..3).all(|c| close(p[k][c], pos[k][c])),
            "grain {k}: {:?} against {:?}",
            p[k],
            pos[k]
        );
    }
    let u = got("velocities");
    for k in 0..n {
        assert!(
            (0..3).all(|c| close(u[k][c], vel[k][c])),
            "grain {k}: {:?} against {:?}",
            u[k],
            vel[k]
        );
    }
    let r: Vec<f64> = v["radius"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(r.iter().zip(&radius).all(|(a, b)| close(*a, *b)));
    // The box as the frame's cell: L along x, the lid's height along y.
    let cell = got("cell");
    assert_eq!(cell[0][0], 0.1);
    assert_eq!(cell[1][1], 0.08);
}
