//! Parallel stepping (`Simulation::set_threads`): reproducible for a given thread count, the
//! same physics as the serial path, and no effect at all below `PARALLEL_MIN_GRAINS`.

mod common3d;

use common3d::{shaken, Shaken};
use granular_damper::core::container::Cuboid;
use granular_damper::core::limits::Limits;
use granular_damper::core::scene::Scene;
use granular_damper::core::simulation::{Simulation, PARALLEL_MIN_GRAINS};
use granular_damper::core::volume::Volume;

/// `grains` paper grains in an open `length × width` box [m], 20 Hz at Aω = 1 m/s.
fn open_box(length: f64, width: f64, grains: usize, seed: u64) -> Shaken {
    let container = Cuboid {
        length,
        width,
        height: None,
        front_back_law: None,
    };
    shaken(container, grains, 20.0, 1.0, seed)
}

/// 2 · 10⁴ grains in 80 × 40 cm.
fn large() -> Shaken {
    open_box(0.8, 0.4, 20_000, 21)
}

/// 300 grains in 20 × 10 cm: below the parallel threshold.
fn small() -> Shaken {
    open_box(0.2, 0.1, 300, 4)
}

/// `steps` steps of `s` on `threads` threads (None: the default, serial).
fn run(s: &Shaken, threads: Option<usize>, steps: u64) -> (Scene<Volume>, Simulation<Volume>) {
    let mut scene = s.scene.clone();
    let mut sim = Simulation::new(s.model, s.dt, &scene, Limits::default()).unwrap();
    if let Some(t) = threads {
        sim.set_threads(t).unwrap();
    }
    sim.run(&mut scene, steps, &mut ()).unwrap();
    (scene, sim)
}

#[test]
fn two_threads_give_bit_identical_runs_of_a_large_scene() {
    let s = large();
    assert!(s.scene.particles.len() >= PARALLEL_MIN_GRAINS);
    // 600 steps: the grains fall onto each other, the list is rebuilt and the grains re-sorted
    // in cell order (every 16 rebuilds) several times.
    let (a, sim_a) = run(&s, Some(2), 600);
    let (b, sim_b) = run(&s, Some(2), 600);
    println!(
        "{} rebuilds, {} contacts",
        sim_a.neighbor_builds(),
        sim_a.last_record().sums.grain_contacts
    );
    assert!(sim_a.neighbor_builds() >= 16, "too few rebuilds");
    assert!(sim_a.last_record().sums.grain_contacts > 1000);
    // Bit for bit: every column of every grain, and the step record.
    assert_eq!(a, b);
    assert_eq!(sim_a.last_record(), sim_b.last_record());
    for (p, q) in a.particles.pos.iter().zip(&b.particles.pos) {
        assert!(p
            .iter()
            .zip(q.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    // The same physics as the serial run: the sums differ in order only (at the chunks'
    // borders), so after 600 steps the states agree to roundoff (1e-9 m). This also holds the
    // re-sorting of the columns to account: the two runs re-sort at different steps (the
    // parallel one rebuilds once more when it switches to chunks), so a re-sort that lost a
    // column (it once left the predicted velocities unsorted) shows here as a jump of mm/s.
    // The grains are compared by id: the columns are re-sorted at different rebuilds.
    let (c, sim_c) = run(&s, None, 600);
    let by_id = |p: &granular_damper::core::particles::Particles<Volume>| {
        let mut v: Vec<_> = p.id.iter().zip(&p.pos).map(|(&i, &x)| (i, x)).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let worst = by_id(&a.particles)
        .iter()
        .zip(&by_id(&c.particles))
        .map(|(p, q)| (p.1 - q.1).norm())
        .fold(0.0, f64::max);
    let (ea, ec) = (sim_a.last_record().energy(), sim_c.last_record().energy());
    println!("parallel vs serial: largest position difference {worst:.2e} m, energy {ea:.9e} vs {ec:.9e} J");
    assert!(worst < 1e-9, "parallel and serial runs differ by {worst} m");
    assert!((ea - ec).abs() < 1e-9 * ea.abs());
    assert_eq!(
        sim_a.last_record().sums.grain_contacts,
        sim_c.last_record().sums.grain_contacts
    );
}

#[test]
fn small_scenes_ignore_the_thread_count() {
    // Below PARALLEL_MIN_GRAINS the serial path runs whatever the thread count: bit-identical.
    let s = small();
    let (a, sim_a) = run(&s, None, 2000);
    let (b, sim_b) = run(&s, Some(2), 2000);
    assert_eq!(a, b);
    assert_eq!(sim_a.last_record(), sim_b.last_record());
}

#[test]
fn zero_threads_are_refused() {
    let container = Cuboid {
        length: 0.2,
        width: 0.1,
        height: None,
        front_back_law: None,
    };
    let s = shaken(container, 10, 20.0, 1.0, 4);
    let mut sim = Simulation::new(s.model, s.dt, &s.scene, Limits::default()).unwrap();
    let e = sim.set_threads(0).unwrap_err();
    assert!(e.to_string().contains("at least 1"), "{e}");
}

#[test]
fn two_threads_give_bit_identical_runs_of_a_large_2d_scene() {
    use granular_damper::core::container::{BoxShape, Container};
    use granular_damper::core::drive::Drive;
    use granular_damper::core::init::{random_bed, InitialState};
    use granular_damper::core::scene::Model;
    // 2 · 10⁴ paper grains in a 20 m open box (the bench's dense-100, 20× longer), 600 steps.
    let law = common3d::paper_law();
    let container = Container {
        length: 20.0,
        height: None,
    };
    let init = InitialState {
        grains: 20_000,
        radius: 0.01,
        radius_spread: 0.1,
        density: 1000.0,
        shape: Default::default(),
        region_height: 2.0 * container.bed_height(20_000, 0.01, 0.1),
        speed: 1.0,
        seed: 1,
    };
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive: Drive::sinusoidal(20.0, 1.0 / (std::f64::consts::TAU * 20.0)),
        gravity: 9.81,
    };
    let start = Scene::new(random_bed(&container, &init).unwrap());
    let run = |threads: usize| {
        let mut scene = start.clone();
        let mut sim = Simulation::new(model, 2e-5, &scene, Limits::default()).unwrap();
        sim.set_threads(threads).unwrap();
        sim.run(&mut scene, 600, &mut ()).unwrap();
        (scene, *sim.last_record())
    };
    let (a, b, c) = (run(2), run(2), run(1));
    assert_eq!(a, b);
    assert!(
        a.1.sums.grain_contacts > 1000,
        "{}",
        a.1.sums.grain_contacts
    );
    // The same physics as serial (roundoff only), compared by grain id.
    let sorted = |s: &Scene| {
        let mut v: Vec<_> = s.particles.id.iter().zip(&s.particles.pos).collect();
        v.sort_by_key(|e| *e.0);
        v.into_iter().map(|e| *e.1).collect::<Vec<_>>()
    };
    let worst = sorted(&a.0)
        .iter()
        .zip(&sorted(&c.0))
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    println!("2D parallel vs serial: largest position difference {worst:.2e} m");
    assert!(worst < 1e-9);
}

#[test]
fn a_scattered_order_is_resorted_at_the_next_rebuild() {
    // The bed is made in random site order, so at first nearly every contact crosses the two
    // chunks' index ranges and is added after them, on one thread. The first parallel pass that
    // sees more than one contact in eight cross re-sorts the grains at the next rebuild, long
    // before the periodic re-sort (every 16 rebuilds).
    let s = large();
    let mut scene = s.scene.clone();
    let mut sim = Simulation::new(s.model, s.dt, &scene, Limits::default()).unwrap();
    sim.set_threads(2).unwrap();
    let mut steps = 0;
    let share = |sim: &Simulation<Volume>| {
        sim.cross_chunk_contributions() as f64 / sim.last_record().sums.grain_contacts as f64
    };
    // Until the first grains touch: the share is then that of a random order.
    while sim.last_record().sums.grain_contacts < 20 {
        sim.run(&mut scene, 1, &mut ()).unwrap();
        steps += 1;
        assert!(steps < 2000, "the grains never met");
    }
    let scattered = share(&sim);
    let builds = sim.neighbor_builds();
    // The next rebuild re-sorts; one more step is a pass over the sorted grains.
    while sim.neighbor_builds() == builds {
        sim.run(&mut scene, 1, &mut ()).unwrap();
    }
    sim.run(&mut scene, 1, &mut ()).unwrap();
    let sorted = share(&sim);
    println!(
        "after {steps} steps: {scattered:.3} of the contacts crossed the chunks; after the \
         rebuild {} ({} rebuilds)",
        sorted,
        sim.neighbor_builds()
    );
    assert!(scattered > 0.5, "the start was not scattered: {scattered}");
    assert!(
        sim.neighbor_builds() < 16,
        "the periodic re-sort came first"
    );
    // Sorted: only the grains within a layer of cells of the chunks' border cross.
    assert!(
        sorted < 0.05,
        "{sorted} of the contacts still cross after the re-sort"
    );
}

#[test]
fn the_chunked_list_holds_every_contact_and_sorts_its_pairs_by_owner() {
    // After a fall with re-sorts, on two threads: the chunks' pairs together hold exactly the
    // brute-force contacts, each chunk's inner pairs join two grains of its range and its border
    // pairs do not (the force pass adds the inner ones with no test).
    use granular_damper::core::neighbors::{brute_force_contacts, list_contacts};
    let (scene, sim) = run(&large(), Some(2), 300);
    let chunks = sim.neighbors().pair_chunks();
    assert_eq!(chunks.len(), 2);
    let inside = |r: &std::ops::Range<usize>, g: u32| r.contains(&(g as usize));
    for c in chunks {
        assert!(c
            .pairs
            .iter()
            .all(|p| inside(&c.range, p.i) && inside(&c.range, p.j)));
        assert!(c
            .border
            .iter()
            .all(|p| !(inside(&c.range, p.i) && inside(&c.range, p.j))));
    }
    let (inner, border) = chunks
        .iter()
        .fold((0, 0), |(a, b), c| (a + c.pairs.len(), b + c.border.len()));
    println!("{inner} inner pairs, {border} border pairs");
    assert!(
        border > 0 && border * 20 < inner,
        "{inner} inner, {border} border"
    );
    let brute = brute_force_contacts(&scene.particles);
    assert!(brute.len() > 1000);
    assert_eq!(list_contacts(sim.neighbors(), &scene.particles), brute);
}

#[test]
fn the_step_part_timer_changes_no_number_and_accounts_for_the_steps() {
    // `damper bench` times the parts of the step to show each one's speed-up: the clock reads
    // must leave every bit as it was, and the parts must add up to the run's wall time.
    let s = small();
    let (a, sim_a) = run(&s, None, 1000);
    let mut b = s.scene.clone();
    let mut sim_b = Simulation::new(s.model, s.dt, &b, Limits::default()).unwrap();
    assert_eq!(
        sim_b.take_step_part_seconds(),
        None,
        "the timer is off by default"
    );
    sim_b.time_step_parts(true);
    let started = std::time::Instant::now();
    sim_b.run(&mut b, 1000, &mut ()).unwrap();
    let wall = started.elapsed().as_secs_f64();
    assert_eq!(a, b);
    assert_eq!(sim_a.last_record(), sim_b.last_record());
    let parts = sim_b.take_step_part_seconds().unwrap();
    println!("{parts:?}, wall {wall:.4} s");
    for (part, seconds) in parts.named() {
        assert!(seconds >= 0.0, "{part}: {seconds} s");
    }
    assert!(parts.forces_and_kick > 0.0 && parts.drift > 0.0);
    // Each part is timed inside the step, the loop around them is not: at most the wall time,
    // and most of it.
    assert!(
        parts.total() <= wall,
        "{} s of parts in {wall} s",
        parts.total()
    );
    assert!(
        parts.total() > 0.5 * wall,
        "{} s of parts in {wall} s",
        parts.total()
    );
    // Taken, the count starts again from zero; switched off, there is none.
    assert_eq!(sim_b.take_step_part_seconds().unwrap().total(), 0.0);
    sim_b.time_step_parts(false);
    assert_eq!(sim_b.take_step_part_seconds(), None);
}
