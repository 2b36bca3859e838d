# The two set-up commands of the README. Each installs what is missing first (idempotent).
.PHONY: setup demo test check lint measure bench surrogate

setup:
	bash scripts/setup.sh

## The main job: policy blob -> firmware under QEMU -> yaw commands.
demo: setup
	bash scripts/demo.sh

## All tests (see scripts/test.sh).
test: setup
	bash scripts/test.sh

## The fast tier for the edit loop (a couple of minutes on a warm cache): lint, then every
## crate's unit tests (scripts/check.sh). `make check PROFILE=release` reuses a release build.
check: setup
	bash scripts/check.sh

## The gates CI runs before `make test`: rustfmt, clippy and rustdoc with -D warnings
## (scripts/lint.sh).
lint: setup
	bash scripts/lint.sh

## Measurements quoted in the README.
measure: setup
	bash scripts/measure-firmware.sh
	cargo bench -p wakesteer-tests --bench controller_step
	cargo run --release -p wakesteer-sim -- bench --surrogate sim/data/del_surrogate.bin

bench: measure

## Regenerate the DEL surrogate, its data and its check (about 45 minutes on 2 cores):
## farm cases (1200 random + 3000 of the paper's case) -> fit (two networks, held-out
## boxes) -> surrogate-check on held-out paper-case boxes (docs/loads.md).
surrogate: setup
	cargo run --release -p wakesteer-sim -- loads-dataset --cases 1200 --paper-cases 3000 --boxes 30 --seed 1 --out sim/data/del_loads.csv
	bash -c 'source scripts/libtorch-env.sh && cargo run --release -p wakesteer-trainer -- surrogate fit --data sim/data/del_loads.csv --paper-weight 1 --ensemble 2 --out sim/data/del_surrogate.bin --holdout-out sim/data/del_surrogate_holdout.csv'
	cargo run --release -p wakesteer-sim -- surrogate-check --surrogate sim/data/del_surrogate.bin --boxes 12 --out docs/validation-data/surrogate_check.csv --md-out docs/validation-data/surrogate_check.md --plot docs/figures/loads_surrogate_check.png --rows-out sim/data/del_surrogate_check.csv --rows-boxes 3 --rows-every 20
