//! Capture-window campaign benchmarks (issue 9, "Speed"): `cargo bench --bench capture`.
//! harness = false; std::time::Instant; one table, side by side in one run.
//!
//! The report's campaign resolution (`capture_table2.ron`: n = 100, RK4 dt = 0.1 s, one
//! facility orbit of 11,176 s plus the 226 s search): the nominal run (start spin phase
//! search included) once, then the same 8 samples on 1 thread and on 2 threads (same bits:
//! checked), with the cost per sample, per node right-hand side (4 RHS per RK4 step), and
//! the wall time this gives for 250 samples (target <= 15 s on 2 cores), for the whole
//! campaign (750) and for 10,000 samples at the quick scenario's resolution (target <= 10
//! minutes). Issue 17: each row beside its goal, with the instruction set the flights ran
//! on and the code path of their two parts (orbit, search window).

use std::time::Instant;

use mxer::capture::window::{nominal, run_campaign_lanes};
use mxer::capture::CaptureScenario;
use mxer::catalogue::Scenario;
use mxer::monitor::NoMonitor;

fn load(name: &str) -> CaptureScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)).expect("scenario") {
        Scenario::Capture(s) => *s,
        _ => panic!("{name} is not a capture scenario"),
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// CPU time of the whole process (all threads), s (user + system, /proc/self/stat, 10 ms
/// ticks): on a shared machine the wall clock also counts other jobs' time on the cores.
fn process_cpu_s() -> f64 {
    let st = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = st.rfind(')').map_or("", |i| &st[i + 2..]);
    let f: Vec<f64> = rest
        .split(' ')
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

/// Seconds per sample on `threads` threads (wall), CPU seconds per sample, the steps per
/// sample and the bits.
fn campaign(
    s: &CaptureScenario,
    threads: usize,
    lanes: usize,
    k: usize,
) -> (f64, f64, u64, Vec<u64>) {
    let nom = nominal(s, &NoMonitor).expect("nominal");
    let pool = mxer::campaign::thread_pool(threads);
    let t0 = Instant::now();
    let c0 = process_cpu_s();
    let c = pool
        .install(|| run_campaign_lanes(s, &nom, 0..k, lanes, &NoMonitor, &|_| {}))
        .expect("campaign");
    let wall = t0.elapsed().as_secs_f64();
    let cpu = process_cpu_s() - c0;
    let steps = c.ok().map(|(_, o)| o.steps).sum::<u64>() / k as u64;
    let bits = c
        .ok()
        .flat_map(|(_, o)| o.errors.iter().flat_map(|e| [e.x_m, e.y_m]))
        .map(f64::to_bits)
        .collect();
    (wall / k as f64, cpu / k as f64, steps, bits)
}

/// Ensemble against solo flights at other node counts of the quick scenario
/// (`MXER_BENCH_LANES_NODES=25,50`; dt scaled as 1/(n - 1) from its 0.5 s at n = 13, the
/// explicit stability limit's scaling): where the lanes stop paying.
fn lanes_by_nodes(list: &str) {
    let w = mxer::capture::ensemble::lane_width();
    for n in list
        .split(',')
        .filter_map(|x| x.trim().parse::<usize>().ok())
    {
        let mut s = load("capture_quick.ron");
        s.campaign.variance_scalings_pct.truncate(1);
        s.campaign.samples = 16;
        s.convergence = None;
        s.phase_portraits = false;
        s.model.nodes = n;
        s.model.integrator.dt_s = 0.5 * 12.0 / (n - 1) as f64;
        let (_, solo, _, b0) = campaign(&s, 1, 1, 16);
        let (_, ens, _, b1) = campaign(&s, 1, w, 16);
        assert_eq!(b0, b1, "ensembles must give the solo bits");
        println!(
            "  quick scenario at n = {n}, dt = {:.4} s: CPU per sample solo {solo:.4} s, ensembles of {w} {ens:.4} s ({:.2}x; load {})",
            s.model.integrator.dt_s,
            solo / ens,
            load_average()
        );
    }
}

fn main() {
    println!(
        "# capture-window benchmarks (load average {})",
        load_average()
    );
    if let Ok(list) = std::env::var("MXER_BENCH_LANES_NODES") {
        lanes_by_nodes(&list);
        return;
    }
    for (name, k) in [("capture_table2.ron", 16usize), ("capture_quick.ron", 32)] {
        let mut s = load(name);
        s.campaign.variance_scalings_pct.truncate(1);
        s.campaign.samples = s.campaign.samples.max(k);
        s.convergence = None;
        s.phase_portraits = false;
        let t0 = Instant::now();
        nominal(&s, &NoMonitor).expect("nominal");
        let nominal_s = t0.elapsed().as_secs_f64();
        let w = mxer::capture::ensemble::lane_width();
        let (one_s, cpu1_s, _, b1s) = campaign(&s, 1, 1, k);
        let (two_s, cpu2_s, _, b2s) = campaign(&s, 2, 1, k);
        let (one, cpu1, steps, b1) = campaign(&s, 1, w, k);
        let (two, cpu2, _, b2) = campaign(&s, 2, w, k);
        assert_eq!(b1, b2, "1 and 2 threads must give the same bits");
        assert_eq!(b1, b1s, "ensembles must give the solo bits");
        assert_eq!(b1, b2s, "ensembles must give the solo bits");
        println!(
            "  side by side, {k} samples, s per sample (wall / CPU): solo flights {one_s:.3} / {cpu1_s:.3} (1 thread), \
             {two_s:.3} / {cpu2_s:.3} (2 threads); ensembles of {w} {one:.3} / {cpu1:.3} (1 thread), {two:.3} / {cpu2:.3} \
             (2 threads); ensemble speed-up {:.2}x (1 thread wall), {:.2}x (2 threads wall), {:.2}x (CPU); the same bits",
            one_s / one,
            two_s / two,
            cpu2_s / cpu2
        );
        let n = s.model.nodes as f64;
        let ns_node_rhs = one * 1e9 / (steps as f64 * 4.0 * n);
        let ns_cpu = cpu1 * 1e9 / (steps as f64 * 4.0 * n);
        println!(
            "{name}: n = {}, dt = {} s, {steps} steps per sample; nominal run {nominal_s:.2} s",
            s.model.nodes, s.model.integrator.dt_s
        );
        println!(
            "  per sample: {one:.3} s on 1 thread, {two:.3} s on 2 threads (speed-up {:.2}x); {ns_node_rhs:.1} ns per node-RHS (wall)",
            one / two
        );
        println!(
            "  CPU per sample: {cpu1:.3} s (1 thread), {cpu2:.3} s (2 threads); {ns_cpu:.1} ns per node-RHS (CPU); \
             2 idle cores would give 250 samples in about {:.0} s (+ nominal)",
            250.0 * cpu2 / 2.0
        );
        let plan = mxer::capture::window::base_plan(&s).expect("plan");
        let k = mxer::capture::flight::kernel_of(&plan, &mxer::capture::window::nominal_params(&s))
            .in_ensembles(w);
        println!(
            "  flights: orbit on the {} path on {} ({} lanes), search window on the {} path",
            k.orbit, k.isa, k.lanes, k.window
        );
        println!("  | work | ISA | 1 thread s | 2 threads s | ns/node-RHS (1 thread) | goal (2 cores) | met |");
        println!("  |---|---|---|---|---|---|---|");
        let goals: &[(usize, f64)] = if name == "capture_table2.ron" {
            &[(250, 15.0), (750, 45.0)]
        } else {
            &[(10_000, 600.0)]
        };
        for &(total, goal) in goals {
            let (t1, t2) = (
                nominal_s + total as f64 * one,
                nominal_s + total as f64 * two,
            );
            println!(
                "  | {total} samples + nominal | {} | {t1:.0} | {t2:.0} | {ns_node_rhs:.1} | <= {goal:.0} s | {} |",
                k.isa,
                if t2 <= goal { "met" } else { "not met" }
            );
        }
    }
}
