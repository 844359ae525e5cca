# rsa — one-command set-up, demo and tests. `make demo` and `make test` install what is missing.
SHELL := /bin/bash
CARGO ?= cargo
APT_PACKAGES := libbullet-dev libclang-dev pkg-config valgrind fonts-dejavu-core
# A one-node Slurm cluster for tests/slurm_cli.rs (installed without recommends: 8 packages;
# nothing is started by the install).
SLURM_PACKAGES := slurmctld slurmd slurm-client munge
DEMO_ARGS ?=

.PHONY: deps build demo test fmt lint unit valgrind bench clean

# $(call apt_install,PACKAGES,FLAGS): apt-get install FLAGS of those PACKAGES not installed yet.
define apt_install
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $(2) $$missing; \
	fi
endef

## Installs the system packages (Debian: Bullet, valgrind, fonts, Slurm for its tests) and the
## Python cross-check packages that are absent.
deps:
	$(call apt_install,$(APT_PACKAGES),)
	$(call apt_install,$(SLURM_PACKAGES),--no-install-recommends)
	@python3 -c "import numpy, sklearn" 2>/dev/null || \
	  (python3 -m pip install -q numpy scikit-learn 2>/dev/null && echo "installed numpy, scikit-learn") || \
	  echo "note: numpy/scikit-learn unavailable; the Python cross-check tests will skip"

build: deps
	$(CARGO) build --release --locked

DEMO_OUT ?= runs/demo

## Trains RSA on PointIMaze-Trap from the embedded default config (into $(DEMO_OUT), replaced on
## each run), then draws the curves and the I / psi heatmaps.
demo: build
	rm -rf $(DEMO_OUT)
	./target/release/rsa train --out $(DEMO_OUT) $(DEMO_ARGS)
	./target/release/rsa viz $(DEMO_OUT)

fmt:
	$(CARGO) fmt --all -- --check

lint:
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings

unit:
	$(CARGO) test --workspace --release --locked

## The Bullet FFI layer under valgrind: a short smoke binary must run with 0 errors, 0 leaks.
valgrind:
	$(CARGO) build --release --locked -p rsa-envs-bullet --example valgrind_smoke
	valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	  ./target/release/examples/valgrind_smoke

## Format, lint, every test of the workspace (release profile: the learning tests need it), valgrind.
test: deps fmt lint unit valgrind

clean:
	$(CARGO) clean
