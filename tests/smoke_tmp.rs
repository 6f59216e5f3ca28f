mod common;
use granular_damper::design::runner;

#[test]
fn smoke() {
    for (va, n) in [(6.0, 1000), (1.0, 1000), (15.0, 1000)] {
        let mut d = common::paper_design(20.0, va, n);
        d.run.cycles_skip = 10;
        d.run.cycles_avg = 10;
        let plan = runner::plan(&d).unwrap();
        let out = runner::run(&plan, None, &mut ()).unwrap();
        let m = &out.measurement;
        println!("Aω={va} dt={:.3e} steps={} wall={:.2}s pps={:.3e} builds={} b={:.4}±{:.4} Pc={:.4} Pw={:.4} dE={:.4} bal={:.2e} ovl={:.3} steady={} {:?}",
            out.timestep.dt, out.steps, out.wall_seconds, out.particle_steps_per_second, out.neighbor_builds,
            m.b, m.b_stderr, m.power_contacts, m.power_walls, m.energy_change_rate, m.energy_balance_rel_error, m.max_overlap_ratio, m.steady, m.channels);
    }
}
