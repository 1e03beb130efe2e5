//! Runtime SIMD dispatch (issue 17 item 1): the release binary is built for the portable
//! baseline (x86-64: SSE2; aarch64: NEON) and picks, once, the widest instruction set the
//! CPU has for the hot kernels (the fused tether RK4, `tether::FastRk4`).
//!
//! **Decision: `#[target_feature]` functions in this one module, not the `pulp` crate.**
//! The crate is `#![deny(unsafe_code)]` (was `forbid`) and this module alone allows it. A
//! kernel is any [`Kernel`] (a struct whose `run` is `#[inline(always)]`, as are the
//! functions it calls); [`run_on`] calls it through a `#[target_feature(enable = ...)]`
//! trampoline, so the whole kernel is inlined into, and compiled for, that instruction set
//! (LLVM auto-vectorises the same scalar source for 2, 4 or 8 doubles per register). `pulp`
//! would keep `forbid(unsafe_code)` but brings its own SIMD type layer, which the kernels do
//! not use (they are plain index loops), a dependency tree, and an ISA choice
//! (x86-64-v3/v4) the run cannot name as precisely; the trampoline is eight lines whose
//! safety argument is one fact checked right before each call.
//!
//! **Same bits on every variant.** The kernels use only IEEE add, sub, mul, div and sqrt,
//! which are correctly rounded in scalar and packed form at every width; rustc emits no
//! fast-math flags, so LLVM neither contracts `a * b + c` into an FMA (even where the
//! variant's features imply FMA, as AVX-512F does) nor uses approximate `rsqrt`/`rcp`, and it
//! does not reorder floating-point reductions. Vectorising a loop across its independent
//! iterations therefore changes no result; `tests/tether_fast.rs` checks every variant the
//! machine has against the baseline (max |Δ| = 0) and that the widest one is the one that
//! runs.
#![allow(unsafe_code)]

use serde::{Deserialize, Serialize};

/// An instruction set a kernel ran on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Isa {
    /// No SIMD baseline known for this architecture (plain scalar code).
    Scalar,
    /// x86-64 baseline: SSE2, 2 doubles per register.
    Sse2,
    /// aarch64 baseline: NEON (Advanced SIMD), 2 doubles per register.
    Neon,
    /// x86-64 AVX2 (and AVX), 4 doubles per register; FMA not enabled.
    Avx2,
    /// x86-64 AVX-512F, 8 doubles per register.
    Avx512,
}

impl Default for Isa {
    fn default() -> Self {
        Isa::baseline()
    }
}

impl std::fmt::Display for Isa {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Isa::Scalar => "scalar",
            Isa::Sse2 => "SSE2",
            Isa::Neon => "NEON",
            Isa::Avx2 => "AVX2",
            Isa::Avx512 => "AVX-512",
        })
    }
}

/// A requested instruction set the CPU (or this build's architecture) does not have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("this CPU does not support {0} (supported here: see mxer::simd::available)")]
pub struct Unsupported(pub Isa);

impl Isa {
    /// What the binary is built for without runtime dispatch.
    pub const fn baseline() -> Isa {
        if cfg!(target_arch = "x86_64") {
            Isa::Sse2
        } else if cfg!(target_arch = "aarch64") {
            Isa::Neon
        } else {
            Isa::Scalar
        }
    }

    /// True when this CPU can run kernels compiled for `self`.
    pub fn is_supported(self) -> bool {
        match self {
            Isa::Scalar => true,
            b if b == Isa::baseline() => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            _ => false,
        }
    }
}

/// Every instruction set this CPU can run a kernel on, narrowest first (the baseline
/// first).
pub fn available() -> Vec<Isa> {
    [Isa::baseline(), Isa::Avx2, Isa::Avx512]
        .into_iter()
        .filter(|i| i.is_supported())
        .collect()
}

/// The widest instruction set this CPU has, detected once per process.
pub fn detected() -> Isa {
    static ISA: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
    *ISA.get_or_init(|| *available().last().unwrap_or(&Isa::baseline()))
}

/// A kernel to run on a chosen instruction set. Implementors mark `run` and everything it
/// calls in the hot loop `#[inline(always)]`, so the trampoline of [`run_on`] compiles them
/// for its instruction set.
pub trait Kernel {
    type Output;
    fn run(self) -> Self::Output;
}

/// Run `k` compiled for `isa`, or say that the CPU lacks it.
#[inline]
pub fn run_on<K: Kernel>(isa: Isa, k: K) -> Result<K::Output, Unsupported> {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 if std::arch::is_x86_feature_detected!("avx2") => {
            // SAFETY: `on_avx2` is `#[target_feature(enable = "avx2")]`; its only
            // precondition is that the CPU executes AVX2 (and AVX) instructions, which
            // `is_x86_feature_detected!("avx2")` has just confirmed.
            Ok(unsafe { on_avx2(k) })
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 if std::arch::is_x86_feature_detected!("avx512f") => {
            // SAFETY: as above for `on_avx512` and AVX-512F, just detected.
            Ok(unsafe { on_avx512(k) })
        }
        b if b == Isa::baseline() || b == Isa::Scalar => Ok(k.run()),
        other => Err(Unsupported(other)),
    }
}

/// Run `k` on the widest instruction set of this CPU ([`detected`]).
#[inline]
pub fn run<K: Kernel>(k: K) -> K::Output {
    let isa = detected();
    match run_on(isa, k) {
        Ok(v) => v,
        Err(_) => unreachable!("detected() returns a supported instruction set"),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn on_avx2<K: Kernel>(k: K) -> K::Output {
    k.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn on_avx512<K: Kernel>(k: K) -> K::Output {
    k.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Sum<'a>(&'a [f64]);
    impl Kernel for Sum<'_> {
        type Output = f64;
        #[inline(always)]
        fn run(self) -> f64 {
            self.0.iter().fold(0.0, |a, b| a + b.sqrt() / (1.0 + b))
        }
    }

    #[test]
    fn every_available_isa_gives_the_baseline_bits() {
        let x: Vec<f64> = (0..1001).map(|i| 0.37 * i as f64 + 1e-3).collect();
        let base = run_on(Isa::baseline(), Sum(&x)).unwrap();
        for isa in available() {
            assert_eq!(
                run_on(isa, Sum(&x)).unwrap().to_bits(),
                base.to_bits(),
                "{isa}"
            );
        }
        assert!(available().contains(&detected()));
    }
}
