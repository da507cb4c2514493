//! No load step allocates: a counting global allocator around forward runs that differ only
//! in their number of steps. Before any point fails (no Woodbury fold, the only allocating
//! event of a step), doubling the steps may add only the logarithmic growth of the curve's
//! point vector and of the Newton workspace; one allocation per step or per Newton iteration
//! would add at least one per extra step.
//!
//! One test in this binary, so that no other test allocates while it counts.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use czm_fit::cohesive::BilinearLaw;
use czm_fit::par::Par;
use czm_fit::solver::{SpecimenModel, SteppingParams};
use czm_fit::specimen::DcbConfig;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations of one run of `model` to `opening_mm` in `steps` steps.
fn allocations(model: &dyn SpecimenModel, law: &BilinearLaw, opening_mm: f64, steps: usize) -> usize {
    let stepping = SteppingParams {
        min_process_zone_nodes: 0,
        ..SteppingParams::new(opening_mm, steps)
    };
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let curve = model.run(law, &stepping).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(curve.stats.failed_points, 0, "a point failed: folds allocate");
    assert!(
        curve.stats.newton_iterations > steps,
        "the process zone was not iterated on"
    );
    after - before
}

#[test]
fn load_steps_do_not_allocate() {
    let Ok(text) = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper_mode1_a50.toml")) else {
        panic!("configs/paper_mode1_a50.toml is part of the project");
    };
    let mut cfg: DcbConfig = toml::from_str(&text).unwrap();
    cfg.discretization.adherend = [4.0, 2.0];
    cfg.discretization.crack_path_dx = Some(2.0);
    cfg.discretization.cohesive = 0.5;
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    // faer on one thread: the pool's own bookkeeping would be counted too
    faer::set_global_parallelism(faer::Par::Seq);
    // up to just before the peak (0.62 mm): the process zone forms, nothing fails yet
    let ssph = cfg.build(Par::Seq).unwrap();
    let beam = cfg.build_beam().unwrap();
    for (name, model) in [("ssph", &ssph as &dyn SpecimenModel), ("beam", &beam)] {
        // a first run pays the libraries' one-time initializations
        allocations(model, &law, 0.55, 50);
        let coarse = allocations(model, &law, 0.55, 100);
        let fine = allocations(model, &law, 0.55, 200);
        println!("{name}: {coarse} allocations in 100 steps, {fine} in 200");
        assert!(
            fine <= coarse + 8,
            "{name}: 100 more steps made {} more allocations",
            fine as i64 - coarse as i64
        );
    }
}
