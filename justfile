# Everyday recipes. The README's two commands work without `just`.

# Open the TUI (optionally on one scenario file)
run *ARGS:
    cargo run --release -- {{ARGS}}

# The whole test suite (what CI runs)
test:
    cargo test --release

# Headless run of a scenario: just headless scenarios/ahp_capture_trade_study.ron --format json
headless FILE *ARGS:
    cargo run --release -- run {{FILE}} {{ARGS}}

# Write a rerun recording: just record scenarios/ahp_capture_trade_study.ron out.rrd
record FILE OUT:
    cargo run --release -- record {{FILE}} -o {{OUT}}

# Check a recording with the pinned viewer's CLI (installs it into the current Python)
verify OUT:
    pip install -q rerun-sdk==0.36.3
    rerun rrd verify {{OUT}}

# Benchmarks (criterion-free, std::time based)
bench:
    cargo bench

# Re-run the snapshot tests writing .snap.new files, then list them for review
snapshots:
    INSTA_UPDATE=new cargo test --release --test snapshots || true
    find snapshots -name '*.snap.new' -print

# Accept reviewed snapshots (after reading every diff)
snapshots-accept:
    for f in snapshots/*.snap.new; do mv "$f" "${f%.new}"; done

# Format and lint as CI would want them
lint:
    cargo fmt --all -- --check
    cargo clippy --release --all-targets -- -D warnings

# The engines, the loader and the fuzz target's library without the TUI and the recorder
# (what .ci/run checks first)
core:
    cargo build --release --no-default-features --lib

# Validate every shipped scenario
check:
    cargo run --release -- list

# Fuzz the scenario loader for SECONDS (needs cargo-fuzz and the nightly toolchain)
fuzz SECONDS="600":
    cd fuzz && cargo +nightly fuzz run scenario corpus/scenario -- -max_total_time={{SECONDS}} -max_len=65536 -timeout=10 -rss_limit_mb=4096
