//! A bounded fuzz suite: mutated bytes into every reader (scenario TOML, envelope CSV,
//! series CSV, NetCDF) and hostile values into the numeric flags. No reader may panic; every run
//! of the binary exits 0, 1 or 2, and an exit 2 carries a message.
//!
//! Every numeric flag of every subcommand also gets 0, negative, huge, NaN, infinite and u64::MAX
//! values, each run bounded in time; every output kind against `/dev/null`, a FIFO, `/dev/full`
//! and a read-only target is in `safety.rs`.
//!
//! Deterministic: the mutations come from a fixed-seed xorshift generator, so a failure repeats.
//! Bounded: a few thousand in-process reads and a few hundred runs of the binary.

use crate::cli::{scratch, stderr};
use crate::weather::fixtures::Era5Fixture;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use stratotether::io::envelope_csv::read_envelope;
use stratotether::io::era5::{read_era5_bytes, Era5Site};
use stratotether::io::wind_csv::read_wind_csv;
use stratotether::scenario::load::Scenario;

/// xorshift64*: a small, fixed-seed source of mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const INTERESTING: &[&[u8]] = &[
    b"NaN",
    b"inf",
    b"-1",
    b"0",
    b"1e308",
    b"-1e308",
    b"\"",
    b",",
    b"\n",
    b"#",
    b"=",
    b"[",
    b"]",
    b"\0",
    b"9999-12-31T23:59:59Z",
];

/// `seed` bytes with a few random flips, insertions, deletions, duplications and truncations.
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(bytes.len() + 1);
        match rng.below(6) {
            0 if at < bytes.len() => bytes[at] = rng.next() as u8,
            1 => bytes.splice(at..at, INTERESTING[rng.below(INTERESTING.len())].iter().copied()).for_each(drop),
            2 if at < bytes.len() => {
                let end = (at + 1 + rng.below(64)).min(bytes.len());
                bytes.drain(at..end);
            }
            3 => {
                let end = (at + rng.below(200)).min(bytes.len());
                let piece = bytes[at..end].to_vec();
                bytes.splice(at..at, piece).for_each(drop);
            }
            4 => bytes.truncate(at),
            _ => {}
        }
    }
    bytes
}

fn no_panic(what: &str, input: &[u8], read: impl FnOnce()) {
    if catch_unwind(AssertUnwindSafe(read)).is_err() {
        let dump = std::env::temp_dir().join(format!("stratotether-fuzz-{what}.bin"));
        let _ = std::fs::write(&dump, input);
        panic!("the {what} reader panicked; the input is in {}", dump.display());
    }
}

fn bundled(path: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[test]
fn mutated_files_never_panic_a_reader() {
    let mut rng = Rng(0x005A_FE10);
    let toml = bundled("scenarios/t1.toml");
    let envelope = bundled("scenarios/wind/siziwangqi-2019-07-envelope.csv");
    // The first three days of the month: a short series keeps each read fast.
    let month = bundled("scenarios/wind/siziwangqi-2019-07-synthetic.csv");
    let month: Vec<u8> = String::from_utf8_lossy(&month)
        .lines()
        .filter(|l| l.starts_with('#') || l.starts_with("time") || l.starts_with("2019-07-0"))
        .take(2_000)
        .flat_map(|l| format!("{l}\n").into_bytes())
        .collect();
    let polar =
        b"time,altitude_m,speed_m_s,direction_deg\n2019-07-01T00:00Z,1440,5,270\n2019-07-01T00:00Z,40000,5,90\n";
    let site = Era5Site { latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1440.0 };
    let netcdf = Era5Fixture::new(2, 21_600, true).new_cds();
    let legacy = Era5Fixture::new(2, 21_600, false).legacy(true);
    let path = Path::new("fuzz.toml");
    for _ in 0..600 {
        let bytes = mutate(&toml, &mut rng);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        no_panic("scenario", &bytes, || drop(Scenario::from_toml(&text, path)));
        let bytes = mutate(&envelope, &mut rng);
        no_panic("envelope", &bytes, || drop(read_envelope(bytes.as_slice(), "fuzz.csv")));
        let bytes = mutate(&month, &mut rng);
        no_panic("series", &bytes, || drop(read_wind_csv(bytes.as_slice(), "fuzz.csv")));
        let bytes = mutate(polar, &mut rng);
        no_panic("series", &bytes, || drop(read_wind_csv(bytes.as_slice(), "fuzz.csv")));
    }
    for k in 0..150 {
        let bytes = mutate(if k % 2 == 0 { &netcdf } else { &legacy }, &mut rng);
        no_panic("netcdf", &bytes, || drop(read_era5_bytes(&bytes, "fuzz.nc", &site)));
    }
}

/// Runs the binary and checks the contract: exit 0/1/2, a message with 2, never a panic, and an
/// end within [`BOUND_S`] (a run without a bound fails the test instead of hanging it).
fn contract(args: &[&str]) {
    let out = bounded(args);
    let err = stderr(&out);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    match out.status.code() {
        Some(0 | 1) => {}
        Some(2) => assert!(err.starts_with("error: ") && err.len() > 10, "{args:?}: exit 2 without a message: {err}"),
        other => panic!("{args:?}: exit {other:?}: {err}"),
    }
}

const HOSTILE: &[&str] = &["NaN", "inf", "-inf", "-1", "0", "0.5", "1e308", "-0", "18446744073709551615", "abc", ""];

/// The longest a hostile run may take, s: every one refused or finished in well under a second.
const BOUND_S: u64 = 60;

/// The binary's output for `args` (run in the repository), killed after [`BOUND_S`].
fn bounded(args: &[&str]) -> std::process::Output {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_stratotether"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    // Drain both pipes on threads, so a talkative run never blocks on a full pipe.
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let stdout = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut bytes).map(|_| bytes).unwrap_or_default()
    });
    let stderr = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut bytes).map(|_| bytes).unwrap_or_default()
    });
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed().as_secs() >= BOUND_S {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} ran past {BOUND_S} s without a bound");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    std::process::Output { status, stdout: stdout.join().unwrap(), stderr: stderr.join().unwrap() }
}

/// Every numeric flag not covered by `hostile_numeric_flags_get_exit_0_1_or_2_with_a_message`,
/// each with `V` where the hostile value goes (short runs: a day of the month, two seconds of
/// motion). The dynamic lift-off's payout rate and segment length and `simulate`'s duration,
/// time step and segments are bounded by the dynamics' own checks and tested there.
const MORE_FLAGS: &[&[&str]] = &[
    &["replay", "scenarios/t1.toml", "-o", "/dev/null", "--to", "2019-07-01T18:00Z", "--profile-every", "V"],
    &["replay", "scenarios/t1.toml", "-o", "/dev/null", "--to", "2019-07-01T18:00Z", "--member", "V"],
    &["launch", "scenarios/t1.toml", "--to", "2019-07-01T06:00Z", "--step-m", "1000", "--safe-factor", "V"],
    &["launch", "scenarios/t1.toml", "--to", "2019-07-01T06:00Z", "--step-m", "1000", "--marginal-factor", "V"],
    &["launch", "scenarios/t1.toml", "--to", "2019-07-01T00:00Z", "--dynamic", "--turbulence", "V"],
    &[
        "launch",
        "scenarios/t1.toml",
        "--to",
        "2019-07-01T00:00Z",
        "--dynamic",
        "--turbulence",
        "light",
        "--turbulence-seeds",
        "V",
    ],
    &[
        "launch",
        "scenarios/t1.toml",
        "--to",
        "2019-07-01T00:00Z",
        "--dynamic",
        "--turbulence",
        "light",
        "--turbulence-seeds",
        "2",
        "--turbulence-percentile",
        "V",
    ],
    &[
        "launch",
        "scenarios/t1.toml",
        "--to",
        "2019-07-01T00:00Z",
        "--dynamic",
        "--optimize-payout",
        "--optimize-max-rate-m-s",
        "V",
    ],
    &["launch", "scenarios/t1.toml", "--to", "2019-07-01T00:00Z", "--dynamic", "--payout-schedule", "V"],
    &["design", "scenarios/t1-design.toml", "--envelope", "V"],
    &["design", "scenarios/t1-design.toml", "--max-ksf", "--envelope", "V"],
    &["sweep", "scenarios/t1.toml", "--param", "ksf", "--values", "V"],
    &["sweep", "scenarios/t1.toml", "--param", "diameter", "--values", "V"],
    &["sweep", "scenarios/t1.toml", "--param", "cbd", "--stage", "flight", "--values", "V"],
    &[
        "wind",
        "synth",
        "scenarios/wind/siziwangqi-2019-07-envelope.csv",
        "--start",
        "2019-07-01",
        "--count",
        "2",
        "--seed",
        "V",
        "-o",
        "/dev/null",
    ],
    &[
        "wind",
        "info",
        "scenarios/wind/siziwangqi-2019-07-synthetic.csv",
        "--lat",
        "41",
        "--lon",
        "V",
        "--ground-altitude-m",
        "0",
    ],
    &[
        "wind",
        "info",
        "tests/data/era5/euroc-2022-10-new-cds.nc",
        "--lat",
        "39.389",
        "--lon",
        "-8.288",
        "--ground-altitude-m",
        "V",
    ],
    &[
        "wind",
        "convert",
        "tests/data/era5/euroc-2022-10-new-cds.nc",
        "--lat",
        "V",
        "--lon",
        "-8.288",
        "--ground-altitude-m",
        "100",
        "-o",
        "/dev/null",
    ],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--change-at-s", "V", "--to-envelope", "p90"],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--change-over-s", "V", "--to-envelope", "p90"],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--payout-m", "V"],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--winch-rate-m-s", "V"],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--every-s", "V", "--csv", "/dev/null"],
    &["simulate", "scenarios/t1.toml", "--duration-s", "2", "--mcap-rate-hz", "V", "--mcap", "/dev/null"],
];

#[test]
fn every_numeric_flag_with_hostile_values_gets_exit_0_1_or_2_within_a_bound() {
    for template in MORE_FLAGS {
        for v in HOSTILE {
            let args: Vec<&str> = template.iter().map(|&a| if a == "V" { *v } else { a }).collect();
            contract(&args);
        }
    }
}

#[test]
fn hostile_numeric_flags_get_exit_0_1_or_2_with_a_message() {
    let dir = scratch("fuzz-flags");
    let out = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let (mcap, csv) = (out("f.mcap"), out("f.csv"));
    let short = ["--from", "2019-07-01T00:00Z", "--to", "2019-07-01T06:00Z"];
    for v in HOSTILE {
        contract(&["solve", "scenarios/t1.toml", "--envelope", v]);
        contract(&["design", "scenarios/t1-design.toml", "--ksf", v]);
        contract(&[
            "replay",
            "scenarios/t1.toml",
            "-o",
            &mcap,
            "--theta-warning-deg",
            v,
            short[0],
            short[1],
            short[2],
            short[3],
        ]);
        // (A tiny positive step is valid and slow, not hostile: 0.5 is left out here.)
        if *v != "0.5" {
            contract(&["launch", "scenarios/t1.toml", "--step-m", v, short[0], short[1], short[2], short[3]]);
        }
        contract(&[
            "launch",
            "scenarios/t1.toml",
            "--design-ksf",
            v,
            "--step-m",
            "1000",
            short[0],
            short[1],
            short[2],
            short[3],
        ]);
        contract(&["sweep", "scenarios/t1.toml", "--param", "altitude", "--values", v]);
        contract(&["sweep", "scenarios/t1.toml", "--param", "cn", "--stage", "flight", "--values", v]);
        let envelope = "scenarios/wind/siziwangqi-2019-07-envelope.csv";
        contract(&["wind", "synth", envelope, "--start", "2019-07-01", "--count", v, "-o", &csv]);
        contract(&[
            "wind",
            "synth",
            envelope,
            "--start",
            "2019-07-01",
            "--count",
            "3",
            "--every",
            &format!("{v}d"),
            "-o",
            &csv,
        ]);
        contract(&[
            "wind",
            "info",
            "scenarios/wind/siziwangqi-2019-07-synthetic.csv",
            "--lat",
            v,
            "--lon",
            "111",
            "--ground-altitude-m",
            "0",
        ]);
    }
    for start in ["9999-12-31T18:00Z", "0000-01-01", "2019-13-01", "-5000-01-01"] {
        contract(&["wind", "synth", "scenarios/wind/siziwangqi-2019-07-envelope.csv", "--start", start, "-o", &csv]);
    }
}
