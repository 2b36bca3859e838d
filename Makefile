# The two set-up commands of the README. Each installs what is missing first (idempotent).
.PHONY: setup demo test measure bench surrogate

setup:
	bash scripts/setup.sh

## The main job: policy blob -> firmware under QEMU -> yaw commands.
demo: setup
	bash scripts/demo.sh

## All tests (see scripts/test.sh).
test: setup
	bash scripts/test.sh

## Measurements quoted in the README.
measure: setup
	bash scripts/measure-firmware.sh
	cargo bench -p wakesteer-tests --bench controller_step
	cargo run --release -p wakesteer-sim -- bench --surrogate sim/data/del_surrogate.bin

bench: measure

## Regenerate the DEL surrogate and its data (about 2 minutes on 2 cores).
surrogate: setup
	cargo run --release -p wakesteer-sim -- loads-dataset --cases 240 --seed 1 --boxes 6 --out sim/data/del_loads.csv
	bash -c 'source scripts/libtorch-env.sh && cargo run --release -p wakesteer-trainer -- surrogate fit --data sim/data/del_loads.csv --out sim/data/del_surrogate.bin --holdout-out sim/data/del_surrogate_holdout.csv'
