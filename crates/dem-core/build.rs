//! Chooses the width of the contact lanes (`law::lanes::LANES`): sets `cfg(dem_lanes4)` for four lanes.
//!
//! Four lanes where the build targets AVX2 or AVX-512 (one 256-bit register per value), two otherwise, and two also on
//! a CPU whose floating-point units are 128 bits wide and split every 256-bit instruction in two (AMD Zen and Zen+:
//! family 17h models below 30h, and Hygon's family 18h). On such a CPU four lanes cost more than two
//! (docs/PERFORMANCE.md, "Contact lanes"). That CPU is recognised when the build targets it by name (`-C
//! target-cpu=znver1`) or targets the host (`-C target-cpu=native`, as `.cargo/config.toml` does) and the host is one.
//! `AGGPACK_DEM_LANES=2` or `=4` at build time overrides the choice (4 only where the build targets AVX2 or AVX-512).
//! The lane width changes no result: every lane computes the same operations as one contact at a time.
use std::env;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(dem_lanes4)");
    println!("cargo::rerun-if-env-changed=AGGPACK_DEM_LANES");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    println!("cargo::rerun-if-changed=build.rs");
    let features = env::var("CARGO_CFG_TARGET_FEATURE").unwrap_or_default();
    let has = |f: &str| features.split(',').any(|x| x == f);
    let wide_registers = has("avx2") || has("avx512vl");
    let four = match env::var("AGGPACK_DEM_LANES").ok().as_deref().map(str::trim) {
        Some("4") => {
            if !wide_registers {
                println!(
                    "cargo::warning=AGGPACK_DEM_LANES=4 needs a build that targets AVX2 or AVX-512; using 2 lanes"
                );
            }
            wide_registers
        }
        Some("2") => false,
        Some(other) => {
            println!("cargo::warning=AGGPACK_DEM_LANES must be 2 or 4, not {other:?}; choosing by the CPU");
            wide_registers && !half_width_fpu()
        }
        None => wide_registers && !half_width_fpu(),
    };
    if four {
        println!("cargo::rustc-cfg=dem_lanes4");
    }
}

/// Whether the build targets a CPU with 128-bit floating-point units that split 256-bit instructions.
fn half_width_fpu() -> bool {
    if env::var("CARGO_CFG_TARGET_ARCH").as_deref() != Ok("x86_64") {
        return false;
    }
    let flags = env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    // The last `-C target-cpu=X` or `-Ctarget-cpu=X`, wherever it stands in the list.
    let mut cpu = None;
    let mut args = flags.split('\x1f');
    while let Some(a) = args.next() {
        let value = if a == "-C" { args.next() } else { a.strip_prefix("-C") };
        if let Some(v) = value.and_then(|v| v.strip_prefix("target-cpu=")) {
            cpu = Some(v.to_owned());
        }
    }
    match cpu.as_deref() {
        Some("znver1") => true,
        Some("native") => host_is_zen1(),
        _ => false,
    }
}

/// AMD family 17h models 00h-2Fh (Zen, Zen+) or Hygon family 18h, read by CPUID on the building machine.
#[cfg(target_arch = "x86_64")]
fn host_is_zen1() -> bool {
    use std::arch::x86_64::__cpuid;
    // CPUID exists on every x86-64 CPU (`__cpuid` is safe since Rust 1.87); leaves 0 and 1 always exist.
    let (v, l1) = (__cpuid(0), __cpuid(1));
    let mut vendor = [0u8; 12];
    vendor[..4].copy_from_slice(&v.ebx.to_le_bytes());
    vendor[4..8].copy_from_slice(&v.edx.to_le_bytes());
    vendor[8..].copy_from_slice(&v.ecx.to_le_bytes());
    let base_family = (l1.eax >> 8) & 0xf;
    let family = if base_family == 0xf { base_family + ((l1.eax >> 20) & 0xff) } else { base_family };
    let model = ((l1.eax >> 4) & 0xf) | (((l1.eax >> 16) & 0xf) << 4);
    match &vendor {
        b"AuthenticAMD" => family == 0x17 && model < 0x30,
        b"HygonGenuine" => family == 0x18,
        _ => false,
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn host_is_zen1() -> bool {
    false
}
