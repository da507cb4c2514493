use czm_fit::verify::run_mms_level;
use czm_fit::weak_form::MlpgParams;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let mut p = MlpgParams::default();
    if args.len() >= 4 {
        p.approx.support_factor = args[0];
        p.subdomain_factor = args[1];
        p.approx.kernel.shape = args[2];
        p.quadrature_points = args[3] as usize;
    }
    for g in [[11, 9], [21, 9], [21, 11], [41, 21], [81, 41], [161, 81]] {
        let (l, _) = run_mms_level(g[0], g[1], 0.0, p, czm_fit::par::Par::default()).unwrap();
        println!("{:>4}x{:<3} u {:.3e} s {:.3e} (s11 {:.2e} s22 {:.2e} s12 {:.2e}) t {:.2}s [asm {:.2} basis(cpu) {:.2} lu {:.2}] nnz {}",
            l.nx, l.ny, l.errors.err_u_l2, l.errors.err_sigma_l2, l.errors.err_s11_l2, l.errors.err_s22_l2, l.errors.err_s12_l2, l.seconds,
            l.assembly.seconds_assembly, l.assembly.cpu_seconds_basis, l.seconds_factorization, l.assembly.nnz);
    }
}
