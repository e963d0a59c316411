//! The workload shared by the track benchmarks: a Bo-Bo locomotive's 8 wheel loads on a window.

use railrubber::track::{TrackModel, WheelLoad};

/// Axle positions 0, 2.8, 11, 13.8 m behind the front one, the front 3 m from the window end.
pub fn axle_positions(spans: usize) -> [f64; 4] {
    let front = (spans as f64 * 0.6 - 3.0).min(16.0);
    [front, front - 2.8, front - 11.0, front - 13.8].map(|x: f64| x.max(0.5))
}

/// One 1e-5 s step: predict, 8 rail-point queries, 8 loads from a stiff contact, evaluate. The
/// loads vary at the sleeper-passing frequency of 70 km/h (32 Hz, +-10 %): under constant loads
/// the track settles and its rates decay into subnormal numbers within ~1e5 steps, after which a
/// long benchmark run times the processor's slow subnormal path instead of the step (a coupled
/// run never gets there: the loads always vary).
#[inline]
pub fn step(t: &mut impl TrackModel, loads: &mut [WheelLoad; 8], xs: &[f64; 4]) {
    thread_local!(static STEP: std::cell::Cell<u64> = const { std::cell::Cell::new(0) });
    let n = STEP.with(|c| {
        let n = c.get();
        c.set(n + 1);
        n
    });
    let p = 1.0e5 * (1.0 + 0.1 * (2.0 * std::f64::consts::PI * 32.0 * 1e-5 * n as f64).sin());
    t.predict(1e-5);
    for (j, l) in loads.iter_mut().enumerate() {
        let x = xs[j / 2];
        let r = t.rail_point(j % 2, x);
        *l = WheelLoad { rail: j % 2, x, fz: p - 1e9 * r.z, fy: 0.1 * p, mx: 0.0 };
    }
    t.set_loads(loads).unwrap();
    t.evaluate();
}

/// The preset Bo-Bo locomotive's axles (0, 2.8, 10.4, 13.2 m from the rear one), rear at 10 m.
#[allow(dead_code)]
pub const BOBO_AXLES: [f64; 4] = [10.0, 12.8, 20.4, 23.2];
