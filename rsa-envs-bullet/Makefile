# rsa-envs-bullet helpers; run from this directory (the workspace target dir is ../target).
# `make valgrind` builds the short smoke binary and runs it under valgrind (about 6 s).

.PHONY: test valgrind bench

test: valgrind
	cargo test --release -p rsa-envs-bullet

valgrind:
	cargo build --release -p rsa-envs-bullet --example valgrind_smoke
	valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
		../target/release/examples/valgrind_smoke

bench:
	cargo run --release -p rsa-envs-bullet --example bench_env -- point-imaze 200000 1
	cargo run --release -p rsa-envs-bullet --example bench_env -- point-imaze-trap 200000 1
	cargo run --release -p rsa-envs-bullet --example bench_env -- point-imaze 100000 5
	cargo run --release -p rsa-envs-bullet --example bench_env -- point-imaze-trap 100000 5
	cargo run --release -p rsa-envs-bullet --example bench_env -- ant-open 20000 5
	cargo run --release -p rsa-envs-bullet --example bench_env -- ant-open 20000 5 2.0
	cargo run --release -p rsa-envs-bullet --example bench_env -- ant-open-trap 20000 5 2.0
	cargo run --release -p rsa-envs-bullet --example bench_env -- hand-reach 20000
	cargo run --release -p rsa-envs-bullet --example bench_env -- hand-manipulate 20000
