# The two set-up commands of the README. Each installs what is missing first (idempotent).
.PHONY: setup demo test measure bench

setup:
	bash scripts/setup.sh

## The main job: policy blob -> firmware under QEMU -> yaw commands.
demo: setup
	bash scripts/demo.sh

## All tests: host workspace (incl. QEMU equivalence and the no-panic link check) and the
## runtime's build for the Cortex-M4F target.
test: setup
	cargo build --manifest-path runtime-nostd/Cargo.toml --target thumbv7em-none-eabihf
	cargo test --workspace
	cd firmware-example && cargo build --release --bin nopanic-check

## Measurements quoted in the README.
measure: setup
	bash scripts/measure-firmware.sh
	cargo bench -p wakesteer-tests --bench controller_step

bench: measure
